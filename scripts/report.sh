#!/usr/bin/env bash
# The long studies: builds, then runs the ctest label `validation` (the paper's reproduction
# checked against its targets (docs/simulator.md), a few minutes). The survival study is a command of its own:
#   build/bin/efish paper --study survival --out out/survival    (20 runs per condition: about 35 min on two cores)
# and so is the paper's open-loop runs on both electric models at the default meshes:
#   build/bin/efish paper --study models --out out/models        (the 3-D runs: about 1.5 h on two cores)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --preset validation
