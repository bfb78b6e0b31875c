#!/usr/bin/env bash
# Figures over many virtual speakers (speakers issue): renders a zoo (scripts/zoo.sh) and runs
# the chain a user runs on each session — calibrate; build-model from the camera alone; track
# apa-ipi-upu — with --truth for the figures only, then prints a row per speaker and the mean and
# the worst of each figure, each marked against its issue's threshold (ok / MISS).
#
#   scripts/zoo-figures.sh calib 8        # calibration figures, 8 speakers
#   scripts/zoo-figures.sh model 8        # + the model from the camera alone
#   scripts/zoo-figures.sh track 8        # + tracking apa-ipi-upu with that model
#   CAMERAS="preset: clean|preset: webcam, seed: 1|preset: webcam, seed: 2" \
#     scripts/zoo-figures.sh calib 8      # one zoo per camera (8 speakers x 3 cameras)
#
# The figure scripts call this with SPEAKERS=N (scripts/calib-figures.sh, model-figures.sh,
# track-figures.sh). Env: ZOO=DIR (default $TMPDIR/zoo-figures), SEED (the zoo's speakers:
# SEED*1000+i, default 1, never the speakers the generic lip shape was learned on, 101..106),
# BUILD (default build), MODEL_ARGS="..." to every build-model (e.g. "--min-skin-share 0.4"
# for the webcam presets' cluttered room), REUSE=1 keeps renders and results already there. Takes about 1 min per
# session for calib, 2 for model, 2.5 for track, on 2 busy cores.
set -euo pipefail
cd "$(dirname "$0")/.."
KIND=${1:?usage: scripts/zoo-figures.sh calib|model|track N}
N=${2:?usage: scripts/zoo-figures.sh calib|model|track N}
case "$KIND" in calib) SCENES="calib" ;; model) SCENES="calib corpus" ;;
  track) SCENES="calib corpus apa-ipi-upu" ;;
  *) echo "zoo-figures: KIND must be calib, model or track" >&2; exit 2 ;; esac
BUILD=${BUILD:-build}
B=$BUILD/bin/mother
ZOO=${ZOO:-${TMPDIR:-/tmp}/zoo-figures}
SEED=${SEED:-1}
CAMERAS=${CAMERAS:-preset: clean}
T=fixtures/target.yaml
[ -x "$B" ] || { echo "zoo-figures: $B not built" >&2; exit 2; }
rows="$ZOO/rows.$KIND.jsonl"
mkdir -p "$ZOO"
: > "$rows"
c=0
IFS='|' read -r -a cams <<< "$CAMERAS"
for cam in "${cams[@]}"; do
  c=$((c + 1))
  Z="$ZOO/cam$c"
  if [ "${REUSE:-0}" != 1 ] || [ ! -s "$(printf '%s/s%02d/%s.mkv' "$Z" "$N" "${SCENES##* }")" ]; then
    CAMERA="$cam" SCENES="$SCENES" BUILD="$BUILD" scripts/zoo.sh "$Z" "$N" "$SEED"
  fi
  for i in $(seq 1 "$N"); do
    d=$(printf '%s/s%02d' "$Z" "$i")
    id=$(sed -n 's/^speaker_id: //p' "$d/speaker.txt")
    echo "zoo-figures: camera $c ($cam), speaker $id: $KIND ..." >&2
    ok=1
    if ! { [ "${REUSE:-0}" = 1 ] && [ -s "$d/calib.json" ]; }; then
      "$B" calibrate "$d/calib.mkv" --layout $T --out "$d/rig.yaml" --report "$d/calib.json" \
        --truth "$d/calib.truth.json" -q > "$d/calibrate.log" 2>&1 || ok=0
    fi
    if [ $ok = 1 ] && [ "$KIND" != calib ] &&
      ! { [ "${REUSE:-0}" = 1 ] && [ -s "$d/model.json" ]; }; then
      "$B" build-model "$d/corpus.mkv" --rig "$d/rig.yaml" --labels "$d/corpus.labels.yaml" \
        --calib-rec "$d/calib.mkv" --layout $T --out "$d/model.yaml" --report "$d/model.json" \
        --truth "$d/corpus.truth.json" ${MODEL_ARGS:-} > "$d/build-model.log" 2>&1 || ok=0
    fi
    if [ $ok = 1 ] && [ "$KIND" = track ] &&
      ! { [ "${REUSE:-0}" = 1 ] && [ -s "$d/track.json" ]; }; then
      "$B" track --source "file:$d/apa-ipi-upu.mkv" --rig "$d/rig.yaml" --model "$d/model.yaml" \
        --out "$d/track.csv" --report "$d/track.json" --truth "$d/apa-ipi-upu.truth.json" \
        --quiet > "$d/track.log" 2>&1 || ok=0
    fi
    python3 - "$d" "$KIND" "$c" "$id" "$ok" >> "$rows" <<'PY'
import json, sys, os
d, kind, cam, sid, ok = sys.argv[1:]
row = {"camera": int(cam), "speaker": int(sid)}
def load(n):
    p = os.path.join(d, n)
    return json.load(open(p)) if os.path.exists(p) and os.path.getsize(p) else None
c = load("calib.json")
if c and "vs_truth" in c:
    o = c["vs_truth"]["ours"]
    row.update({"calib_rms_px": c["rms_px"]["all"] if isinstance(c["rms_px"], dict) else c["rms_px"],
                "mirror_normal_deg": o["mirror_normal_deg"], "mirror_distance_mm": o["mirror_distance_mm"],
                "focal_pct": o["focal_pct"], "points_rms_mm": o["points_rms_mm"]})
m = load("model.json") if kind != "calib" else None
if m:
    e = m.get("errors_mm", {})
    v = m.get("variance", {}).get("total")
    row.update({"beads_mm": e.get("beads"), "lips_mm": e.get("lips"),
                "incisors_mm": e.get("incisors"), "misnamed": m.get("misnamed"),
                "loo_mm": m.get("loo_rmse_mm"), "variance_pct": None if v is None else 100 * v})
t = load("track.json") if kind == "track" else None
if t:
    row.update({"rms_over_oracle": t.get("rms_over_oracle"), "track_points_mm": t.get("points_rmse_mm"),
                "head_deg": t.get("head_rot_err_deg"), "head_mm": t.get("head_trans_err_mm"),
                "lost": t.get("lost")})
if ok != "1":
    row["failed"] = True
    for log in ("track.log", "build-model.log", "calibrate.log"):
        p = os.path.join(d, log)
        if os.path.exists(p) and os.path.getmtime(p) >= os.path.getmtime(os.path.join(d, "speaker.txt")):
            lines = [l.strip() for l in open(p, errors="replace") if l.strip()]
            if lines and ("mother" in lines[-1] or "error" in lines[-1].lower()):
                row["error"] = lines[-1][:200]
                break
print(json.dumps(row))
PY
  done
done
python3 - "$rows" "$KIND" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
kind = sys.argv[2]
# (key, label, threshold, higher is better)
figs = [("calib_rms_px", "cal px<=0.3", 0.3, False), ("mirror_normal_deg", "n deg<=0.1", 0.1, False),
        ("mirror_distance_mm", "d mm<=0.5", 0.5, False), ("focal_pct", "f %<=0.3", 0.3, False),
        ("points_rms_mm", "pts mm<=0.3", 0.3, False)]
if kind != "calib":
    figs += [("beads_mm", "beads<=0.3", 0.3, False), ("lips_mm", "lips<=0.6", 0.6, False),
             ("incisors_mm", "inc<=0.5", 0.5, False), ("misnamed", "misn=0", 0, False),
             ("loo_mm", "loo<=1", 1.0, False), ("variance_pct", "var>=95", 95, True)]
if kind == "track":
    figs += [("rms_over_oracle", "rms/or<=1.1", 1.1, False), ("track_points_mm", "tpts<=0.8", 0.8, False),
             ("head_deg", "head<=0.5d", 0.5, False), ("head_mm", "head<=1mm", 1.0, False),
             ("lost", "lost=0", 0, False)]
def cell(v, t, hi):
    if v is None: return "%12s" % "—"
    good = v >= t if hi else v <= t
    return "%12s" % ("%.3g %s" % (v, "ok" if good else "MISS"))
print("=== %s figures over %d sessions (camera, speaker) ===" % (kind, len(rows)))
print("%-12s" % "cam/speaker" + "".join("%12s" % l for _, l, _, _ in figs))
for r in rows:
    name = "%d/%d%s" % (r["camera"], r["speaker"], " FAIL" if r.get("failed") else "")
    print("%-12s" % name + "".join(cell(r.get(k), t, hi) for k, _, t, hi in figs))
for what in ("mean", "worst"):
    line = "%-12s" % what
    for k, _, t, hi in figs:
        v = [r[k] for r in rows if r.get(k) is not None]
        if not v: line += "%12s" % "—"; continue
        x = sum(v) / len(v) if what == "mean" else (min(v) if hi else max(v))
        line += cell(x, t, hi)
    print(line)
for r in rows:
    if r.get("error"): print("  %d/%d: %s" % (r["camera"], r["speaker"], r["error"]))
fails = sum(1 for r in rows if r.get("failed"))
print("%d of %d sessions failed a step (see the logs in each session folder)" % (fails, len(rows)))
PY
