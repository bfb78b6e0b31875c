#!/usr/bin/env bash
# Model figures (issue 5, "Done when"): the 64 points measured on the corpus fixture and on the
# corpus re-rendered with another seed (fixtures/scenes/corpus.yaml, seed 33), each through a rig
# calibrated on fixtures/calib.mkv (as a user would) and the calibration session's rigid beads,
# against the truth; prints one table: beads / lips / incisors RMS (mm), leave-one-out
# reconstruction, variance explained, the guided PCA's steps, misnamed beads and which
# parameters' loadings match their labels, each figure marked against the issue's threshold.
# Usage: scripts/model-figures.sh [BUILD_DIR]   (default build)
#   OUT=DIR keeps everything there (default $TMPDIR/model-figures); REUSE=1 keeps the render and
#   rig already there; MODEL_ARGS="..." goes to both `mother build-model` runs (e.g.
#   "--jpeg-restore 0" for the plain decode). Takes ~5 min (2 shared cores).
set -euo pipefail
cd "$(dirname "$0")/.."
# SPEAKERS=N: the same figures over N virtual speakers instead (scripts/zoo-figures.sh; CAMERAS=
# "preset: webcam, seed: 1|..." one zoo per camera draw).
if [ -n "${SPEAKERS:-}" ]; then BUILD="${1:-build}" exec scripts/zoo-figures.sh model "$SPEAKERS"; fi
BIN="${1:-build}/bin/mother"
OUT="${OUT:-${TMPDIR:-/tmp}/model-figures}"
mkdir -p "$OUT"
have() { [ "${REUSE:-0}" = 1 ] && [ -s "$1" ]; }

have "$OUT/rig.yaml" ||
  "$BIN" calibrate fixtures/calib.mkv --layout fixtures/target.yaml --out "$OUT/rig.yaml" -q \
    > "$OUT/calibrate.log" 2>&1 ||
    { echo "model-figures: calibrate failed, see $OUT/calibrate.log" >&2; exit 1; }
if ! have "$OUT/seed33.mkv"; then
  sed 's/^seed: .*/seed: 33/' fixtures/scenes/corpus.yaml > "$OUT/seed33.yaml"
  "$BIN" simulate "$OUT/seed33.yaml" --out "$OUT/seed33.mkv" --truth "$OUT/seed33.truth.json" \
    --labels "$OUT/seed33.labels.yaml" --quiet
fi

for v in fixture seed33; do
  if [ "$v" = fixture ]; then P=fixtures/corpus; else P="$OUT/seed33"; fi
  echo "build-model $v ..." >&2
  # shellcheck disable=SC2086
  "$BIN" build-model "$P.mkv" --rig "$OUT/rig.yaml" --labels "$P.labels.yaml" \
    --calib-rec fixtures/calib.mkv --layout fixtures/target.yaml \
    --truth "$P.truth.json" ${MODEL_ARGS:-} \
    --out "$OUT/$v.model.yaml" --report "$OUT/$v.json" > "$OUT/$v.log" 2>&1 ||
    { echo "model-figures: build-model $v failed, see $OUT/$v.log" >&2; exit 1; }
done

python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
def mark(v, lim, ge=False):
    return "ok" if (v >= lim if ge else v <= lim) else "MISS"
print("%-8s %-16s %-16s %-16s %-14s %-14s %-9s %s" % (
    "corpus", "beads mm <= 0.3", "lips mm <= 0.6", "incisors <= 0.5", "LOO mm <= 1",
    "variance >= 95", "misnamed", "loadings match labels"))
for v in ("fixture", "seed33"):
    r = json.load(open("%s/%s.json" % (out, v)))
    e = r["errors_mm"]
    var = 100 * r["variance"]["total"]
    bad = [l["name"] for l in r["loadings"] if not l["ok"]]
    print("%-8s %-16s %-16s %-16s %-14s %-14s %-9d %s" % (
        v, "%.3f %s" % (e["beads"], mark(e["beads"], 0.3)),
        "%.3f %s" % (e["lips"], mark(e["lips"], 0.6)),
        "%.3f %s" % (e["incisors"], mark(e["incisors"], 0.5)),
        "%.3f %s" % (r["loo_rmse_mm"], mark(r["loo_rmse_mm"], 1.0)),
        "%.2f %s" % (var, mark(var, 95, True)), r["misnamed_beads"]["total"],
        "all" if not bad else "all but " + ", ".join(bad)))
    print("         steps (%%): %s" % " ".join("%.1f" % (100 * x) for x in r["variance"]["steps"]))
PY
