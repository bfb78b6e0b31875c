#!/usr/bin/env bash
# Sets everything up (packages, build) and runs the whole test suite (CTest + GoogleTest), then
# the parsers under the sanitizers (scripts/fuzz.sh: replays and a short fixed-seed fuzz), then
# the capture and calib rooms' tests under ASan + UBSan (scripts/sanitize.sh ci).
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
# Every parser of user files under ASan + UBSan (libFuzzer targets, clang, build-fuzz/): the
# crashes found before (fuzz/regressions/), the seeds, then 500 inputs each from a fixed seed.
FUZZ_RUNS=500 bash scripts/fuzz.sh 0
# The capture and calib tests (recordings, rigs, layouts, the capture thread) built with ASan +
# UBSan (build-asan/); the whole suite and TSan are `scripts/sanitize.sh address|thread`.
bash scripts/sanitize.sh ci
