#!/usr/bin/env bash
# README command 2: installs the dependencies, builds, and runs the default test suite
# (every ctest label but `validation`). Exits non-zero when a test fails.
# Long studies: `ctest --preset validation` (or scripts/report.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --preset release
