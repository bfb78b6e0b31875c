#!/bin/sh
# Regenerates the simulator fixtures (fixtures/target.yaml, fixtures/X.mkv, X.truth.json,
# X.labels.yaml) and the scene pictures (docs/img/scene-X.png) with build/bin/mother.
#
#   scripts/regen-fixtures.sh            # committed scenes: calib corpus apa-ipi-upu heldout
#   scripts/regen-fixtures.sh --all      # also vcv and free (large: not committed)
#   MOTHER=build-sim/bin/mother scripts/regen-fixtures.sh
#
# Rendering is deterministic: the same scene and seed give the same bytes, and
# tests/sim/fixtures_test.cpp checks that the first frames re-render identically. Keep all of
# fixtures/ under 20 MB (the test checks that too).
set -eu
cd "$(dirname "$0")/.."
MOTHER=${MOTHER:-build/bin/mother}
[ -x "$MOTHER" ] || { echo "regen-fixtures: $MOTHER not built (cmake --build build --target mother)" >&2; exit 2; }
mkdir -p fixtures docs/img
"$MOTHER" simulate --write-layout fixtures/target.yaml
scenes="calib corpus apa-ipi-upu heldout"
[ "${1:-}" = "--all" ] && scenes="$scenes vcv free"
for s in $scenes; do
  case "$s" in
    calib) labels="" ;;
    *) labels="--labels fixtures/$s.labels.yaml" ;;
  esac
  case "$s" in
    calib|corpus|apa-ipi-upu|heldout) out=fixtures ;;
    *) out=${OUT:-/tmp/mother-fixtures}; mkdir -p "$out"; labels="--labels $out/$s.labels.yaml" ;;
  esac
  # The pictured frame: something telling (an open [a] with teeth, a [p] closure, ...).
  case "$s" in
    corpus) snap=1 ;; apa-ipi-upu) snap=23 ;; heldout) snap=10 ;; calib) snap=30 ;; vcv) snap=60 ;; *) snap=150 ;;
  esac
  # shellcheck disable=SC2086
  "$MOTHER" simulate "fixtures/scenes/$s.yaml" --out "$out/$s.mkv" --truth "$out/$s.truth.json" \
    $labels --png "docs/img/scene-$s.png" --snapshot-frame "$snap"
done
du -cb fixtures/* | tail -1
