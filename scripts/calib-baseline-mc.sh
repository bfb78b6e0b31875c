#!/usr/bin/env bash
# How often ours beats the stereoCalibrate baseline when the detector has no bias (issue 4,
# "ours at least as accurate as the baseline in every figure"): the calibration fixture's
# sightings, each corner replaced by the truth's projection plus Gaussian noise (calibrate
# --truth-corners SIGMA, a fresh seed per run), calibrated N times with the baseline on the same
# corners. Prints, per figure, the RMS over the runs of ours and of the baseline and in how many
# runs ours was at least as good: what a single session's comparison can be expected to show.
# Usage: scripts/calib-baseline-mc.sh [BUILD_DIR]   (default build; ~20 s per run)
#   N=8 runs, SIGMA=0.04 px per coordinate, REC / TRUTH (default the fixture), OUT=DIR keeps the
#   reports (default $TMPDIR/calib-baseline-mc), CALIB_ARGS="..." goes to every calibrate.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${1:-build}/bin/mother"
OUT="${OUT:-${TMPDIR:-/tmp}/calib-baseline-mc}"
N="${N:-8}"
SIGMA="${SIGMA:-0.04}"
REC="${REC:-fixtures/calib.mkv}"
TRUTH="${TRUTH:-fixtures/calib.truth.json}"
mkdir -p "$OUT"
rm -f "$OUT"/run.*.json
for s in $(seq 1 "$N"); do
  echo "run $s/$N (seed $s)" >&2
  # shellcheck disable=SC2086
  "$BIN" calibrate "$REC" --layout fixtures/target.yaml --out "$OUT/run.$s.yaml" \
    --report "$OUT/run.$s.json" --truth "$TRUTH" -q --baseline --truth-corners "$SIGMA" \
    --truth-corners-views both --truth-corners-seed "$s" ${CALIB_ARGS:-} > "$OUT/run.$s.log"
done
python3 - "$OUT" "$SIGMA" <<'PY'
import glob, json, math, sys
out, sigma = sys.argv[1], sys.argv[2]
figs = [("mirror_normal_deg", "mirror normal (deg)"), ("mirror_distance_mm", "mirror distance (mm)"),
        ("focal_pct", "focal length (%)"), ("principal_point_px", "principal point (px)"),
        ("points_rms_mm", "points (mm)"), ("camera_from_head_rot_rms_deg", "head rotation (deg)"),
        ("camera_from_head_t_rms_mm", "head translation (mm)")]
runs = [json.load(open(f))["vs_truth"] for f in sorted(glob.glob(out + "/run.*.json"))]
print("%d runs, truth corners + N(0, %s px) in both views" % (len(runs), sigma))
print("%-24s %12s %12s %18s" % ("figure", "ours RMS", "baseline RMS", "ours <= baseline"))
rms = lambda v: math.sqrt(sum(x * x for x in v) / len(v))
every = [True] * len(runs)
for k, label in figs:
    o = [r["ours"][k] for r in runs]
    b = [r["baseline"][k] for r in runs]
    win = [x <= y for x, y in zip(o, b)]
    every = [e and w for e, w in zip(every, win)]
    print("%-24s %12.4f %12.4f %13d / %d" % (label, rms(o), rms(b), sum(win), len(runs)))
print("runs where ours is at least as good in every figure: %d / %d" % (sum(every), len(runs)))
PY
