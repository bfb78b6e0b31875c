#!/bin/sh
# Renders N simulated recording sessions of N different virtual speakers (a "zoo") for the
# figure scripts: OUT/s01/ .. OUT/sNN/, each with the calibration, training corpus, [apa ipi upu]
# and free-speech scenes (fixtures/scenes/*.yaml) as X.mkv + X.truth.json (+ X.labels.yaml).
#
#   scripts/zoo.sh /tmp/zoo 8            # speakers 1001..1008, the default seed 1
#   scripts/zoo.sh /tmp/zoo 8 3          # another zoo: speakers 3001..3008
#   BUILD=build-sim scripts/zoo.sh /tmp/zoo 2        # another build's bin/mother
#   SCENES="calib corpus" BEADS=24 scripts/zoo.sh /tmp/zoo 2
#   CAMERA="preset: webcam, seed: 2" scripts/zoo.sh /tmp/zoo 8   # every scene's camera: block
#                                    # (default: the scenes' own, the clean preset)
#
# Session i (1..N) is one person: speaker id = SEED * 1000 + i (never 0, the base speaker; N is
# at most 999 so zoos of different seeds never share a speaker), the same id and bead layout in
# all its scenes. Each session has its own scene seeds (noise, head motion):
# (SEED * 1000 + i) * 10 + k for its k-th scene. OUT/sNN/speaker.txt records both.
# Rendering is deterministic: the same arguments give the same bytes.
set -eu
cd "$(dirname "$0")/.."
usage() { echo "usage: scripts/zoo.sh OUT N [SEED]   (N in 1..999, SEED >= 0)" >&2; exit 2; }
[ $# -ge 2 ] && [ $# -le 3 ] || usage
OUT=$1
N=$2
SEED=${3:-1}
case "$N" in '' | *[!0-9]*) usage ;; esac
case "$SEED" in '' | *[!0-9]*) usage ;; esac
[ "$N" -ge 1 ] && [ "$N" -le 999 ] || usage
BUILD=${BUILD:-build}
MOTHER=${MOTHER:-$BUILD/bin/mother}
SCENES=${SCENES:-calib corpus apa-ipi-upu free}
BEADS=${BEADS:-32}
if [ ! -x "$MOTHER" ]; then
  echo "zoo: $MOTHER not built (cmake --build $BUILD --target mother)" >&2
  exit 2
fi
for s in $SCENES; do
  [ -f "fixtures/scenes/$s.yaml" ] || { echo "zoo: no scene fixtures/scenes/$s.yaml" >&2; exit 2; }
done
nscenes=$(echo $SCENES | wc -w)
start=$(date +%s)
i=1
while [ "$i" -le "$N" ]; do
  dir=$(printf '%s/s%02d' "$OUT" "$i")
  mkdir -p "$dir"
  id=$((SEED * 1000 + i))
  printf 'speaker_id: %s\nbeads_count: %s\ncamera: {%s}\nscene_seeds:\n' "$id" "$BEADS" \
    "${CAMERA:-preset: clean}" > "$dir/speaker.txt"
  k=0
  for s in $SCENES; do
    k=$((k + 1))
    seed=$((id * 10 + k))
    printf '  %s: %s\n' "$s" "$seed" >> "$dir/speaker.txt"
    labels=""
    [ "$s" = calib ] || labels="--labels $dir/$s.labels.yaml"
    printf 'zoo: session %d/%d (speaker %s), scene %d/%d: %s ... ' "$i" "$N" "$id" "$k" \
      "$nscenes" "$s" >&2
    t0=$(date +%s)
    scene="fixtures/scenes/$s.yaml"
    if [ -n "${CAMERA:-}" ]; then
      scene="$dir/$s.scene.yaml"
      # The copy lives elsewhere: its relative layout path is made absolute.
      sed -e "s/^camera: .*/camera: {$CAMERA}/" -e "s|^\(  layout: \)\.\./|\1$PWD/fixtures/|" \
        "fixtures/scenes/$s.yaml" > "$scene"
      grep -q "^camera: {$CAMERA}" "$scene" || { echo "zoo: $s.yaml has no camera: line" >&2; exit 2; }
    fi
    # shellcheck disable=SC2086
    "$MOTHER" simulate "$scene" --speaker "$id" --beads "$BEADS" \
      --seed "$seed" --out "$dir/$s.mkv" --truth "$dir/$s.truth.json" $labels --quiet
    echo "$(($(date +%s) - t0)) s" >&2
  done
  i=$((i + 1))
done
echo "zoo: $N sessions in $OUT ($(($(date +%s) - start)) s)" >&2
