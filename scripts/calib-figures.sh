#!/usr/bin/env bash
# Calibration figures (issue 4, "Done when"): renders the calibration scene and variants (other
# seeds, mirror angles 40–50°, sensor noise σ 1–4), calibrates each with `mother calibrate
# --truth`, and prints our errors beside the baseline's, then a one-line summary per variant.
# Usage: scripts/calib-figures.sh [BUILD_DIR]   (default build-calib; needs `mother simulate`)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${1:-build-calib}/bin/mother"
OUT="${TMPDIR:-/tmp}/calib-figures"
mkdir -p "$OUT"
variants=(
  "fixture:"
  "seed12:--seed 12"
  "seed13:--seed 13"
  "angle40:--mirror-angle 40"
  "angle50:--mirror-angle 50"
  "noise1:--noise 1"
  "noise4:--noise 4"
)
summary=()
for v in "${variants[@]}"; do
  name="${v%%:*}"; args="${v#*:}"
  if [ "$name" = fixture ] && [ -f fixtures/calib.mkv ] && [ -f fixtures/calib.truth.json ]; then
    rec=fixtures/calib.mkv; truth=fixtures/calib.truth.json
  else
    rec="$OUT/$name.mkv"; truth="$OUT/$name.truth.json"
    # shellcheck disable=SC2086
    "$BIN" simulate fixtures/scenes/calib.yaml $args --out "$rec" --truth "$truth" >/dev/null 2>&1
  fi
  echo "=== $name ($rec) ==="
  "$BIN" calibrate "$rec" --layout fixtures/target.yaml --out "$OUT/$name.rig.yaml" \
    --report "$OUT/$name.json" --truth "$truth" -q | sed -n '/^vs truth/,$p'
  summary+=("$(python3 - "$OUT/$name.json" "$name" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); o = r["vs_truth"]["ours"]; b = r["vs_truth"]["baseline"]
ok = (o["rms_px"] <= 0.3 and o["mirror_normal_deg"] <= 0.1 and o["mirror_distance_mm"] <= 0.5
      and o["focal_pct"] <= 0.3 and o["points_rms_mm"] <= 0.3
      and o["camera_from_head_rot_rms_deg"] <= 0.2 and o["camera_from_head_t_rms_mm"] <= 0.5)
keys = ["mirror_normal_deg", "mirror_distance_mm", "focal_pct", "points_rms_mm",
        "camera_from_head_rot_rms_deg", "camera_from_head_t_rms_mm"]
beats = all(o[k] <= b[k] for k in keys)
print("%-8s rms %.3f px  n %.3f deg  d %.2f mm  f %.3f %%  pts %.3f mm  head %.3f deg %.2f mm"
      "  | thresholds %s, beats baseline %s" % (sys.argv[2], o["rms_px"], o["mirror_normal_deg"],
      o["mirror_distance_mm"], o["focal_pct"], o["points_rms_mm"],
      o["camera_from_head_rot_rms_deg"], o["camera_from_head_t_rms_mm"],
      "met" if ok else "MISSED", "yes" if beats else "NO"))
PY
)")
done
echo "=== summary (ours; thresholds: rms 0.3 px, n 0.1 deg, d 0.5 mm, f 0.3 %, pts 0.3 mm, head 0.2 deg 0.5 mm) ==="
printf '%s\n' "${summary[@]}"
