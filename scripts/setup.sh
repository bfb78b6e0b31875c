#!/usr/bin/env bash
# Installs every Debian 12 package mother needs (idempotent, non-interactive), then
# configures and builds into build/. Usage: scripts/setup.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."

PKGS=(
  build-essential cmake pkg-config git ca-certificates
  libopencv-dev opencv-data libeigen3-dev libapriltag-dev libjpeg-dev
  libglfw3-dev libepoxy-dev libglm-dev libcamera-dev
  libv4l-dev v4l-utils
  libavformat-dev libavcodec-dev libavutil-dev libswscale-dev ffmpeg
  libespeak-ng-dev espeak-ng liblo-dev liblo-tools
  libceres-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  xvfb xauth libgl1-mesa-dri mesa-utils ccache
  clang libfuzzer-14-dev
  libdlib-dev libdlib-data
  libtinygltf-dev
  python3-matplotlib
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi

# The Khronos glTF validator (a JS library; scripts/gltf-validate.js is its command line) for
# `mother export`'s tests, which skip without it.
# node/npm from Debian only when missing (a nodesource node ships its own npm, which Debian's
# npm package would conflict with).
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
if ! command -v npm > /dev/null; then
  echo "setup: installing nodejs npm"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get install -y -q --no-install-recommends nodejs npm ||
    echo "setup: no nodejs/npm: the glTF validator tests will skip"
fi
if ! [ -d "$(npm root -g 2>/dev/null)/gltf-validator" ]; then
  echo "setup: installing the glTF validator (npm install -g gltf-validator)"
  $SUDO npm install -g gltf-validator ||
    echo "setup: npm install failed: the glTF validator tests will skip"
fi

[ "${1:-}" = "--no-build" ] && exit 0
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
