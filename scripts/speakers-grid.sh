#!/bin/sh
# The README's picture of the virtual speakers: 8 speakers (ids 1..8 by default), one rendered
# frame each (direct view + mirror view, rest posture, still head, no sensor noise), labelled,
# in a 4x2 grid at half size: docs/img/speakers-grid.png (a 256-colour PNG, ~200 KB).
#
#   scripts/speakers-grid.sh                     # build/bin/mother, speakers 1..8
#   BUILD=build-sim scripts/speakers-grid.sh
#   IDS="1 2 3 4 11 12 13 14" OUT=/tmp/grid.png scripts/speakers-grid.sh
#
# Needs ffmpeg (scripts/setup.sh installs it). Deterministic up to ffmpeg's palette choice.
set -eu
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
MOTHER=${MOTHER:-$BUILD/bin/mother}
IDS=${IDS:-1 2 3 4 5 6 7 8}
OUT=${OUT:-docs/img/speakers-grid.png}
[ -x "$MOTHER" ] || { echo "speakers-grid: $MOTHER not built" >&2; exit 2; }
command -v ffmpeg > /dev/null || { echo "speakers-grid: ffmpeg not found" >&2; exit 2; }
[ "$(echo $IDS | wc -w)" -eq 8 ] || { echo "speakers-grid: IDS must list 8 speakers" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The rest posture, a still head, the corpus scene's 5 mm beads.
cat > "$tmp/rest.yaml" <<'YAML'
name: rest
seed: 1
speaker: {bead_diameter_mm: 5.0}
head_motion: {scale: 0}
motion:
  postures:
    - {name: rest, phoneme: _, frames: 1}
YAML
inputs=""
filters=""
k=0
for id in $IDS; do
  echo "speakers-grid: speaker $id" >&2
  "$MOTHER" simulate "$tmp/rest.yaml" --speaker "$id" --noise 0 --quiet --out "$tmp/$id.mkv" \
    --png "$tmp/$id.png" --snapshot-frame 0
  inputs="$inputs -i $tmp/$id.png"
  filters="$filters[$k:v]scale=iw/2:ih/2,drawtext=text='speaker $id':x=6:y=6:fontsize=14"
  filters="$filters:fontcolor=white:box=1:boxcolor=black@0.5[t$k];"
  k=$((k + 1))
done
mkdir -p "$(dirname "$OUT")"
layout="0_0|w0_0|w0+w1_0|w0+w1+w2_0|0_h0|w0_h0|w0+w1_h0|w0+w1+w2_h0"
# shellcheck disable=SC2086
ffmpeg -hide_banner -loglevel error -y $inputs -filter_complex \
  "${filters}[t0][t1][t2][t3][t4][t5][t6][t7]xstack=inputs=8:layout=$layout,split[a][b];
   [a]palettegen=max_colors=256:stats_mode=full[p];[b][p]paletteuse=dither=none" \
  -frames:v 1 "$OUT"
echo "speakers-grid: $OUT ($(wc -c < "$OUT") bytes)" >&2
