#!/usr/bin/env bash
# Calibration figures (issue 4, "Done when"): the committed calibration fixture and re-rendered
# variants of fixtures/scenes/calib.yaml (other seeds; mirror angles 40, 45, 50°; sensor noise
# σ 1, 2, 4), each calibrated with `mother calibrate --truth`; prints the figures of every
# variant, then a table: each figure, ours / baseline, and whether ours meets the issue's
# threshold ("ok"/"MISS") and is at least as good as the baseline ("<=b"/">b").
# The variants inherit the scene's 120 frames and 4×4 sensor supersampling.
# Usage: scripts/calib-figures.sh [BUILD_DIR]   (default build; ~1–3 min per variant on a
#   busy 2-core machine)
#   OUT=DIR keeps the renders there (default $TMPDIR/calib-figures); REUSE=1 keeps renders
#   already there; CALIB_ARGS="--no-refine" (etc.) is passed to every `mother calibrate`.
#   GRID=1: each variant first gets an intrinsics session (fixtures/scenes/grid.yaml, a tag grid
#   held close, rendered with the variant's seed / mirror angle / noise), calibrated with
#   --intrinsics-only; the bite-plane session then runs with --intrinsics (baseline: the same
#   fixed intrinsics), so the table compares the two-session workflow.
#   SEEDS="21 22 ..." adds a variant per scene seed (~1 min each): with the table's last rows
#   (RMS over the variants, and how many variants ours wins per figure) that shows what to
#   expect of one session, where a single variant shows one draw of the detector's noise.
set -euo pipefail
cd "$(dirname "$0")/.."
# SPEAKERS=N: the same figures over N virtual speakers instead (scripts/zoo-figures.sh; CAMERAS=
# "preset: webcam, seed: 1|..." one zoo per camera draw).
if [ -n "${SPEAKERS:-}" ]; then BUILD="${1:-build}" exec scripts/zoo-figures.sh calib "$SPEAKERS"; fi
BIN="${1:-build}/bin/mother"
OUT="${OUT:-${TMPDIR:-/tmp}/calib-figures}"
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
for s in ${SEEDS:-}; do variants+=("seed$s:--seed $s"); done
names=()
for v in "${variants[@]}"; do
  name="${v%%:*}"; args="${v#*:}"
  if [ "$name" = fixture ]; then
    rec=fixtures/calib.mkv; truth=fixtures/calib.truth.json
  else
    rec="$OUT/$name.mkv"; truth="$OUT/$name.truth.json"
    [ "${REUSE:-0}" = 1 ] && [ -s "$rec" ] && [ -s "$truth" ] ||
    # shellcheck disable=SC2086
    "$BIN" simulate fixtures/scenes/calib.yaml $args --out "$rec" --truth "$truth" --quiet
  fi
  intr=()
  if [ "${GRID:-0}" = 1 ]; then
    g="$OUT/$name.grid"
    [ "${REUSE:-0}" = 1 ] && [ -s "$g.mkv" ] ||
    # shellcheck disable=SC2086
    "$BIN" simulate fixtures/scenes/grid.yaml $args --out "$g.mkv" --truth "$g.truth.json" --quiet
    echo "=== $name: intrinsics session ($g.mkv) ==="
    "$BIN" calibrate "$g.mkv" --layout fixtures/grid.yaml --intrinsics-only --out "$g.rig.yaml" \
      --report "$g.json" --truth "$g.truth.json" -q | grep -E 'focal|principal'
    intr=(--intrinsics "$g.rig.yaml")
  fi
  echo "=== $name ($rec) ==="
  "$BIN" calibrate "$rec" --layout fixtures/target.yaml --out "$OUT/$name.rig.yaml" \
    --report "$OUT/$name.json" --truth "$truth" -q --baseline "${intr[@]}" ${CALIB_ARGS:-} |
    sed -n '/coverage/p;/^vs truth/,$p'
  names+=("$name")
done
python3 - "$OUT" "${names[@]}" <<'PY'
import json, sys
out, names = sys.argv[1], sys.argv[2:]
figs = [("rms_px", "RMS px", 0.3), ("mirror_normal_deg", "n deg", 0.1),
        ("mirror_distance_mm", "d mm", 0.5), ("focal_pct", "f %", 0.3),
        ("points_rms_mm", "pts mm", 0.3), ("camera_from_head_rot_rms_deg", "head deg", 0.2),
        ("camera_from_head_t_rms_mm", "head mm", 0.5)]
print("=== ours / baseline per variant (threshold: ok/MISS; vs baseline: <=b / >b) ===")
print("%-8s" % "variant" + "".join("%24s" % ("%s <= %g" % (l, t)) for _, l, t in figs))
for n in names:
    r = json.load(open("%s/%s.json" % (out, n)))
    o, b = r["vs_truth"]["ours"], r["vs_truth"].get("baseline", {})
    row = "%-8s" % n
    for k, _, t in figs:
        bv = b.get(k)
        cmp = "" if bv is None else ("<=b" if o[k] <= bv else ">b")
        row += "%24s" % ("%.3f/%s %s %s" % (o[k], "-" if bv is None else "%.3f" % bv,
                                             "ok" if o[k] <= t else "MISS", cmp))
    print(row)
rows = [json.load(open("%s/%s.json" % (out, n)))["vs_truth"] for n in names]
rms = lambda v: (sum(x * x for x in v) / len(v)) ** 0.5
row, wins = "%-8s" % "RMS", "%-8s" % "wins"
for k, _, t in figs:
    o = [r["ours"][k] for r in rows]
    b = [r.get("baseline", {}).get(k) for r in rows]
    if None in b:
        row += "%24s" % ("%.3f/-" % rms(o))
        wins += "%24s" % "-"
        continue
    row += "%24s" % ("%.3f/%.3f %s" % (rms(o), rms(b), "<=b" if rms(o) <= rms(b) else ">b"))
    wins += "%24s" % ("%d/%d <=b" % (sum(x <= y for x, y in zip(o, b)), len(o)))
print(row + "   (RMS over the %d variants)" % len(rows))
print(wins + "   (variants where ours <= baseline)")
print("(RMS is a fit residual: the baseline's two free cameras have more unknowns than ours)")
PY
