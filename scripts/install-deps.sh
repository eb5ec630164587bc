#!/usr/bin/env bash
# Installs every Debian package that efish needs to build, test, draw figures and run its services,
# and the viewer page's npm packages (apps/efish/viewer/package-lock.json: three.js, uPlot, and
# playwright-core for its browser test). Idempotent, non-interactive; Debian's packages and the
# npm registry only.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git clang-format
  libeigen3-dev libceres-dev libsuitesparse-dev libgoogle-glog-dev libgflags-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  libcli11-dev libyaml-cpp-dev nlohmann-json3-dev
  libzmq3-dev cppzmq-dev
  libopenmpi-dev openmpi-bin
  libtbb-dev
  pybind11-dev python3-dev python3-yaml
  python3 python3-numpy python3-matplotlib python3-zmq
  libcpp-httplib-dev chromium
)
# Node.js and npm (the viewer's page libraries): the machine's own when it has them, else Debian's.
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
else
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The viewer's npm packages, exactly as the lock file pins them (skipped when already installed).
viewer="$(dirname "$0")/../apps/efish/viewer"
if cmp -s "$viewer/package-lock.json" "$viewer/node_modules/.efish-installed-lock.json"; then
  echo "install-deps: viewer npm packages already installed"
else
  echo "install-deps: npm ci in apps/efish/viewer"
  npm ci --prefix "$viewer" --no-audit --no-fund --loglevel=error
  cp "$viewer/package-lock.json" "$viewer/node_modules/.efish-installed-lock.json"
fi
