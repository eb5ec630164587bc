#!/usr/bin/env bash
# Redraws docs/architecture.png: the CMake targets of efish and what each links (cmake
# --graphviz, rendered by Graphviz's dot; installs the Debian package graphviz if needed).
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v dot >/dev/null; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends graphviz
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > CMakeGraphVizOptions.cmake <<'OPT'
set(GRAPHVIZ_EXTERNAL_LIBS OFF)
set(GRAPHVIZ_GENERATE_PER_TARGET OFF)
set(GRAPHVIZ_GENERATE_DEPENDERS OFF)
set(GRAPHVIZ_IGNORE_TARGETS "test_.*;efish_testing;bench_.*;gmock.*;gtest.*")
OPT
trap 'rm -rf "$work" CMakeGraphVizOptions.cmake' EXIT
cmake --preset release --graphviz="$work/efish.dot" >/dev/null
# Short names (efish::x -> x), no legend, and only the edges that are not implied by others
# (tred: transitive reduction), drawn bottom (core) to top (the tool).
python3 - "$work/efish.dot" > "$work/short.dot" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
text = re.sub(r"subgraph clusterLegend \{.*?\n\}\n", "", text, flags=re.S)
text = re.sub(r'label = "efish_(\w+)\\n\(efish::\w+\)", shape = (?:octagon|pentagon)',
              r'label = "\1", shape = box, style = rounded', text)
text = text.replace('label = "efish", shape = egg', 'label = "efish (tool)", shape = box')
text = text.replace(" [ style = dotted ]", "")
print(text)
PY
tred "$work/short.dot" | dot -Tpng -Gdpi=100 -Grankdir=BT -o docs/architecture.png
echo "docs/architecture.png written"
