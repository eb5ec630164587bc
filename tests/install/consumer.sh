#!/usr/bin/env bash
# Installs the built efish into a fresh prefix, then configures, builds and runs the example
# programs of examples/cpp against it with find_package(efish) (docs/architecture.md).
# Usage: consumer.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
test -x "$work/prefix/bin/efish"
test -f "$work/prefix/lib/cmake/efish/efishConfig.cmake"
test -f "$work/prefix/include/efish/electric/electric_model.h"
cmake -S "$src/examples/cpp" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log"
cmake --build "$work/build" -j2 >"$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/build/currents" | tee "$work/currents.txt"
grep -q '^e5 ' "$work/currents.txt"
"$work/build/swim" | tee "$work/swim.txt"
"$work/build/run_scenario" "$src/scenarios/default.yaml" | tee "$work/run.txt"
grep -q 'example: time limit after 2.00 s' "$work/run.txt"
# The installed tool finds its own figure scripts and the paper's scenarios under share/efish.
"$work/prefix/bin/efish" --version
test -f "$work/prefix/share/efish/paper/runs.yaml"
# The Python module, from the prefix with the PYTHONPATH docs/python.md gives.
# (Under the sanitizers the uninstrumented interpreter needs their runtimes loaded first.)
preload=()
if [[ -n "${EFISH_PYTHON_PRELOAD:-}" ]]; then
  preload=(env "LD_PRELOAD=$EFISH_PYTHON_PRELOAD" ASAN_OPTIONS=detect_leaks=0)
fi
PYTHONPATH="$work/prefix/lib/python3/site-packages" "${preload[@]}" /usr/bin/python3 -c "
import efish
assert efish.__file__.startswith('$work/prefix/'), efish.__file__
s = efish.load_scenario('$work/prefix/share/efish/scenarios/default.yaml')
print('python: efish from', efish.__file__, 'loads', s.name)
"
echo "consumer: installed package configured, built and ran"
