#!/bin/bash
# scripts/readme-shots.sh — redraws the README's avatar pictures from a demo run:
#   docs/img/view-{neutral,a,u,p}.png   mother view, the whole head, lit (380×480 of 640×480);
#   docs/img/avatar-clean.png           the face alone, unlit: neutral, [a], [u] (3 × 340×360).
# The postures are rows of the demo's track of [apa ipi upu]: [a] frame 22, [u] 126, [p] 131.
#   bash scripts/readme-shots.sh [DEMO_OUT]     (default demo-out, from `mother demo --out`)
# Needs xvfb-run and ffmpeg (both installed by scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-demo-out}
BIN=${BIN:-build/bin/mother}
IMG=docs/img
for f in "$OUT/model.yaml" "$OUT/track.csv" "$BIN"; do
  [ -e "$f" ] || { echo "readme-shots: $f not found (run mother demo --out $OUT first)" >&2; exit 2; }
done
tmp=$(mktemp -d /tmp/readme-shots.XXXX)
trap 'rm -rf "$tmp"' EXIT
row() {  # row NAME FRAME: a one-row parameter CSV of the track's frame
  head -1 "$OUT/track.csv" > "$tmp/$1.csv"
  awk -F, -v f="$2" 'NR > 1 && $1 == f' "$OUT/track.csv" >> "$tmp/$1.csv"
  [ "$(wc -l < "$tmp/$1.csv")" -eq 2 ] || { echo "readme-shots: no frame $2 in $OUT/track.csv" >&2; exit 2; }
}
shot() {  # shot NAME CROP [view options...]
  local name=$1 crop=$2
  shift 2
  local params=()
  [ "${name%%-*}" = neutral ] || params=(--params "$tmp/${name%%-*}.csv")
  xvfb-run -a "$BIN" view --model "$OUT/model.yaml" "${params[@]}" --frames 3 --no-overlay \
    --no-loop "$@" --screenshot "$tmp/$name-full.png" > /dev/null
  ffmpeg -loglevel error -y -i "$tmp/$name-full.png" -vf "crop=$crop" "$tmp/$name.png"
}
row a 22
row u 126
row p 131
for p in neutral a u p; do
  shot "$p" 380:480:130:0
  cp "$tmp/$p.png" "$IMG/view-$p.png"
done
for p in neutral a u; do shot "$p-face" 340:360:150:58 --no-head --light 0; done
ffmpeg -loglevel error -y -i "$tmp/neutral-face.png" -i "$tmp/a-face.png" -i "$tmp/u-face.png" \
  -filter_complex hstack=inputs=3 "$IMG/avatar-clean.png"
echo "readme-shots: wrote $IMG/view-{neutral,a,u,p}.png and $IMG/avatar-clean.png from $OUT"
