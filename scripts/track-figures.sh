#!/usr/bin/env bash
# Tracking figures (issue 7, "Done when"): the committed [apa] [ipi] [upu] fixture, re-rendered
# variants of fixtures/scenes/apa-ipi-upu.yaml (another seed, sensor noise σ 4, head motion ×2)
# and fixtures/scenes/free.yaml (free speech, larger head motion, a dimming light), each tracked
# with both methods (gn, seed) against its truth; prints one table: the tracking RMS beside the
# paper's reference errors (rms_oracle, rms_neutral, rms_training — the paper's 12.8 vs 10 and
# 19.4), the ratio rms/oracle, the 3D points and head pose errors, lost frames and speed, each
# figure marked against the issue's threshold (ok / MISS); then gn against seed on the same
# frames: the fit-time ratio (>= 30) beside both methods' RMS, 3D points and head rotation errors
# (the issue: ">= 30x faster than seed at equal or lower error"), and seed stopped on each frame
# as soon as it reaches gn's RMS there (--seed-target: the speed-up at equal error).
# Usage: scripts/track-figures.sh [BUILD_DIR]   (default build)
#   OUT=DIR keeps everything there (default $TMPDIR/track-figures); REUSE=1 keeps renders,
#   rig, model and track reports already there; RIG=truth tracks with each recording's true
#   rig instead of the rig calibrated on fixtures/calib.mkv; METHODS="gn seed" (default);
#   SEED_FRAMES=N tracks only the first N frames with seed (0.2-0.5 s a frame on a loaded
#   machine; default 0 = all); TRACK_ARGS="..." goes to every `mother track`. Takes ~10 min with
#   seed on every frame (2 shared cores), ~5 min with SEED_FRAMES=40.
set -euo pipefail
cd "$(dirname "$0")/.."
# SPEAKERS=N: the same figures over N virtual speakers instead (scripts/zoo-figures.sh; CAMERAS=
# "preset: webcam, seed: 1|..." one zoo per camera draw).
if [ -n "${SPEAKERS:-}" ]; then BUILD="${1:-build}" exec scripts/zoo-figures.sh track "$SPEAKERS"; fi
BIN="${1:-build}/bin/mother"
OUT="${OUT:-${TMPDIR:-/tmp}/track-figures}"
METHODS="${METHODS:-gn seed}"
mkdir -p "$OUT"
have() { [ "${REUSE:-0}" = 1 ] && [ -s "$1" ]; }

# The rig: calibrated on the calibration fixture (as a user would), or the truth's.
if [ "${RIG:-calib}" != truth ]; then
  have "$OUT/rig.yaml" ||
    "$BIN" calibrate fixtures/calib.mkv --layout fixtures/target.yaml --out "$OUT/rig.yaml" -q \
      >"$OUT/calibrate.log"
fi
rig_of() { echo "$OUT/rig.yaml"; }

# The model from the camera alone: the corpus measured with the calibration's bead reference;
# its points, bead reference and textures beside it.
if ! have "$OUT/model.yaml"; then
  "$BIN" build-model fixtures/corpus.mkv --rig "$OUT/rig.yaml" --labels fixtures/corpus.labels.yaml \
    --calib-rec fixtures/calib.mkv --layout fixtures/target.yaml \
    --out "$OUT/model.yaml" >"$OUT/model.log" 2>&1
fi

variants=(
  "fixture:apa-ipi-upu:"
  "seed32:apa-ipi-upu:--seed 32"
  "noise4:apa-ipi-upu:--noise 4"
  "motion2:apa-ipi-upu:--head-motion 2"
  "free:free:"
)
names=()
for v in "${variants[@]}"; do
  name="${v%%:*}"; rest="${v#*:}"; scene="${rest%%:*}"; args="${rest#*:}"
  if [ "$name" = fixture ]; then
    rec=fixtures/apa-ipi-upu.mkv; truth=fixtures/apa-ipi-upu.truth.json
    labels=fixtures/apa-ipi-upu.labels.yaml
  else
    rec="$OUT/$name.mkv"; truth="$OUT/$name.truth.json"; labels="$OUT/$name.labels.yaml"
    have "$rec" && have "$truth" ||
    # shellcheck disable=SC2086
    "$BIN" simulate "fixtures/scenes/$scene.yaml" $args --out "$rec" --truth "$truth" \
      --labels "$labels" --quiet
  fi
  for m in $METHODS; do
    max=0
    [ "$m" = seed ] && max="${SEED_FRAMES:-0}"
    echo "=== $name, $m ($rec) ==="
    if have "$OUT/$name.$m.json"; then echo "(kept)"; continue; fi
    # shellcheck disable=SC2086
    "$BIN" track --source "file:$rec" --rig "$(rig_of "$truth")" --model "$OUT/model.yaml" \
      --method "$m" --truth "$truth" --labels "$labels" --max-frames "$max" \
      --training fixtures/corpus.mkv \
      --out "$OUT/$name.$m.csv" --plot "$OUT/$name.$m.png" --report "$OUT/$name.$m.json" \
      --quiet ${TRACK_ARGS:-}
  done
  # gn on seed's frames only (SEED_FRAMES caps them): the comparison's gn figures.
  if [ "${SEED_FRAMES:-0}" != 0 ] && [[ " $METHODS " == *" gn "* ]] &&
     [[ " $METHODS " == *" seed "* ]] && ! have "$OUT/$name.gn_seedframes.json"; then
    # shellcheck disable=SC2086
    "$BIN" track --source "file:$rec" --rig "$(rig_of "$truth")" --model "$OUT/model.yaml" \
      --method gn --truth "$truth" --max-frames "$SEED_FRAMES" \
      --out "$OUT/$name.gn_seedframes.csv" --report "$OUT/$name.gn_seedframes.json" \
      --quiet ${TRACK_ARGS:-}
  fi
  # seed at gn's error: each frame stopped as soon as its RMS reaches gn's on that frame (the
  # time seed needs to do what gn did: the speed-up at equal error).
  gn_csv="$OUT/$name.gn.csv"
  [ "${SEED_FRAMES:-0}" != 0 ] && gn_csv="$OUT/$name.gn_seedframes.csv"
  if [[ " $METHODS " == *" gn "* ]] && [[ " $METHODS " == *" seed "* ]] &&
     ! have "$OUT/$name.seed_at_gn.json"; then
    echo "=== $name, seed stopped at gn's error ==="
    # shellcheck disable=SC2086
    "$BIN" track --source "file:$rec" --rig "$(rig_of "$truth")" --model "$OUT/model.yaml" \
      --method seed --seed-target "$gn_csv" --truth "$truth" --max-frames "${SEED_FRAMES:-0}" \
      --out "$OUT/$name.seed_at_gn.csv" --report "$OUT/$name.seed_at_gn.json" \
      --quiet ${TRACK_ARGS:-}
  fi
  names+=("$name")
done

python3 - "$OUT" "$METHODS" "${names[@]}" <<'PY'
import json, os, sys
out, methods, names = sys.argv[1], sys.argv[2].split(), sys.argv[3:]
# (key, column, threshold or None, how the threshold reads)
cols = [("frames", "frames", None), ("rms", "rms", None), ("rms_oracle", "oracle", None),
        ("rms_neutral", "neutral", None), ("rms_training", "train", None),
        ("rms_over_oracle", "ratio<=1.1", 1.1), ("points_rmse_mm", "pts<=0.8mm", 0.8),
        ("head_rot_err_deg", "rot<=0.5deg", 0.5), ("head_trans_err_mm", "trans<=1mm", 1.0),
        ("lost_frames", "lost=0", 0), ("fps", "fps", None), ("fit_fps", "fit_fps", None),
        ("fit_fps_tracking", "fit_fps_trk", None)]
def fit_us(r):  # median fit time per frame on the tracker thread's CPU clock (one core)
    t = r["timings_us"]
    return t.get("fit_cpu_median", t["fit_median"])
def get(r, k):
    v = r.get(k)
    return v["mean"] if isinstance(v, dict) else v
print("=== tracking figures (paper: 12.8 +- 0.8, optimum 10, neutral 19.4; "
      "ok/MISS vs the issue) ===")
print("%-8s %-5s" % ("variant", "meth") + "".join("%15s" % c for _, c, _ in cols))
rows = {}
for n in names:
    for m in methods:
        p = os.path.join(out, "%s.%s.json" % (n, m))
        if not os.path.exists(p):
            continue
        r = json.load(open(p))
        rows[(n, m)] = r
        line = "%-8s %-5s" % (n, m)
        for k, _, t in cols:
            v = get(r, k)
            if v is None:
                line += "%15s" % "-"
            elif k in ("frames", "lost_frames"):
                line += "%15s" % ("%d%s" % (v, "" if t is None else (" ok" if v <= t else " MISS")))
            else:
                mark = "" if t is None else (" ok" if v <= t else " MISS")
                line += "%15s" % ("%.2f%s" % (v, mark))
        print(line)
if "gn" in methods and "seed" in methods:
    print("=== gn vs seed on the same frames: fit time per frame (median, CPU clock: a mean over "
          "few frames is the first frame's settling and face detection), speed-up (>= 30), rms, 3D points "
          "and head rotation errors (gn equal or lower: ok) ===")
    print("%-8s %6s %9s %9s %9s %15s %15s %15s" % ("variant", "frames", "gn ms", "seed ms",
          "x faster", "rms gn/seed", "pts gn/seed", "rot gn/seed"))
    for n in names:
        g, s = rows.get((n, "gn")), rows.get((n, "seed"))
        if not g or not s:
            continue
        # gn's figures over the frames seed tracked (SEED_FRAMES may cap them)
        p = os.path.join(out, "%s.gn_seedframes.json" % n)
        if s["frames"] < g["frames"] and os.path.exists(p):
            g = json.load(open(p))
        gm, sm = fit_us(g), fit_us(s)
        def pair(k):
            a, b = get(g, k), get(s, k)
            if a is None or b is None:
                return "-"
            return "%.2f/%.2f %s" % (a, b, "ok" if a <= b + 1e-9 else "hi")
        x = sm / gm if gm else 0
        print("%-8s %6d %9.2f %9.2f %9s %15s %15s %15s" % (
            n, s["frames"], gm / 1e3, sm / 1e3, "%.1f %s" % (x, "ok" if x >= 30 else "MISS"),
            pair("rms"), pair("points_rmse_mm"), pair("head_rot_err_deg")))
    print("=== gn vs seed stopped at gn's error on each frame (time to target): seed's fit time "
          "per frame, speed-up at equal error (>= 30), frames where seed reached gn's RMS (the "
          "others ran to seed's convergence, their time counted), rms and truth errors ===")
    print("%-8s %6s %9s %9s %9s %9s %15s %15s %15s" % ("variant", "frames", "gn ms", "seed ms",
          "x faster", "reached", "rms gn/seed", "pts gn/seed", "rot gn/seed"))
    import csv
    for n in names:
        g = rows.get((n, "gn"))
        p = os.path.join(out, "%s.seed_at_gn.json" % n)
        if not g or not os.path.exists(p):
            continue
        s = json.load(open(p))
        gp = os.path.join(out, "%s.gn_seedframes.json" % n)
        gc = os.path.join(out, "%s.gn.csv" % n)
        if s["frames"] < g["frames"] and os.path.exists(gp):
            g = json.load(open(gp))
            gc = os.path.join(out, "%s.gn_seedframes.csv" % n)
        def rms_by_seq(path):
            return {r["sequence"]: float(r["rms"]) for r in csv.DictReader(open(path))}
        grms, srms = rms_by_seq(gc), rms_by_seq(os.path.join(out, "%s.seed_at_gn.csv" % n))
        reached = sum(1 for k, v in srms.items() if k in grms and v <= grms[k] + 1e-9)
        gm, sm = fit_us(g), fit_us(s)
        def pair(k):
            a, b = get(g, k), get(s, k)
            return "-" if a is None or b is None else "%.2f/%.2f" % (a, b)
        x = sm / gm if gm else 0
        print("%-8s %6d %9.2f %9.2f %9s %9s %15s %15s %15s" % (
            n, s["frames"], gm / 1e3, sm / 1e3, "%.1f %s" % (x, "ok" if x >= 30 else "MISS"),
            "%d/%d" % (reached, len(srms)), pair("rms"), pair("points_rmse_mm"),
            pair("head_rot_err_deg")))
    def dec_ms(r):
        t = r["timings_us"]
        return t.get("decode_cpu_median", t["decode_median"]) / 1e3
    print("(MJPEG decode per frame, median CPU: %s ms; gn's fit / decode: %s)" % (
        ", ".join("%s %.2f" % (n, dec_ms(rows[(n, "gn")])) for n in names if (n, "gn") in rows),
        ", ".join("%s %.2f" % (n, fit_us(rows[(n, "gn")]) / 1e3 / dec_ms(rows[(n, "gn")]))
                  for n in names if (n, "gn") in rows)))
PY
