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
# ... and the viewer's page with its libraries, which it serves (docs/viewer.md).
test -f "$work/prefix/share/efish/viewer/vendor/three/three.module.js"
"$work/prefix/bin/efish" run "$src/scenarios/default.yaml" --set simulation.duration_s=1 --no-plot \
  --out "$work/run" >/dev/null
"$work/prefix/bin/efish" view "$work/run" --port 0 >"$work/view.txt" 2>/dev/null &
view=$!
for _ in $(seq 1 200); do grep -q 'efish view: http' "$work/view.txt" && break; sleep 0.1; done
url=$(grep -o 'http://[^ ]*' "$work/view.txt")
/usr/bin/python3 -c "
import urllib.request, json
for page in ('index.html', 'vendor/uplot/uPlot.iife.min.js', 'api/mode'):
    body = urllib.request.urlopen('$url' + page, timeout=30).read()
    assert len(body) > 10, page
assert json.loads(urllib.request.urlopen('${url}api/mode').read())['mode'] == 'replay'
print('viewer: the installed tool serves its installed page')
"
kill -INT $view; wait $view || true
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
