#!/bin/sh
# Regenerates fixtures/pattern.mkv: 50 frames of the synthetic test pattern (capture/
# test_pattern.hpp), MJPEG q85, 320x240, 25 fps, with the "driver" dropping sequences 12, 13 and
# 30 (two gaps, three frames missing) and frame 40 flagged corrupt (its JPEG cut in half), as
# a camera would deliver them. --bitexact makes the bytes deterministic for a given libjpeg
# (Debian 12: libjpeg-turbo 2.1.5) and FFmpeg (5.1); tests/capture/recording_fixture_test.cpp
# checks what matters, not the bytes.
#
#   scripts/regen-pattern.sh [path/to/mother]     (default: $MOTHER_BIN or build/bin/mother)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
mother=${1:-${MOTHER_BIN:-$root/build/bin/mother}}
out="$root/fixtures/pattern.mkv"
"$mother" record --source 'pattern:frames=50,drop=12:13:30,corrupt=40' --format MJPG \
  --size 320x240 --fps 25 --bitexact --out "$out"
"$mother" info "$out"
