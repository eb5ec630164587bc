#!/usr/bin/env bash
# README command 1: installs the dependencies, builds, and runs the main job into out/main/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=out/main
mkdir -p "$out"
build/bin/efish --version
build/bin/efish run scenarios/default.yaml --out "$out/run"
build/bin/efish currents scenarios/default.yaml --field -1:1:161,-0.75:0.75:121 --out "$out"
build/bin/efish convergence bem --out "$out/convergence"
build/bin/efish convergence bem3d --out "$out/convergence"
build/bin/efish validate dynamics --out "$out/validate"
build/bin/efish validate hydro --out "$out/validate"
echo "main job: outputs in $out/"
echo "next, to watch the run in a browser: build/bin/efish view $out/run --field $out/field.csv   (then open the address it prints)"
