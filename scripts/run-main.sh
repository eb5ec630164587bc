#!/usr/bin/env bash
# README command 1: installs the dependencies, builds, and runs the main job into out/main/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=out/main
mkdir -p "$out"
build/bin/efish --version
build/bin/efish run --check scenarios/default.yaml > "$out/scenario.resolved.yaml"
echo "main job: resolved scenario in $out/scenario.resolved.yaml"
