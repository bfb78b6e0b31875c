#!/usr/bin/env bash
# Sets everything up (packages, build) and runs the whole test suite (CTest + GoogleTest).
# Usage: bash scripts/test.sh   (as root on a fresh Debian 12, or any machine setup.sh prepared)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Windows and OpenGL tests need a display: use the one we have or a private Xvfb.
if [ -z "${DISPLAY:-}" ] && command -v Xvfb >/dev/null; then
  Xvfb :97 -screen 0 1280x1024x24 -nolisten tcp >/dev/null 2>&1 &
  xvfb_pid=$!
  trap 'kill $xvfb_pid 2>/dev/null || true' EXIT
  export DISPLAY=:97
fi
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 600
