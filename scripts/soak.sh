#!/usr/bin/env bash
# Soak of the live path (issue 29, "Soak"): `mother track` for MINUTES on the fake V4L2 device,
# paced at 30 fps and looping, with faults injected every few seconds, sampled once a second,
# drawn, and judged.
#
#   scripts/soak.sh MINUTES [BUILD_DIR]       e.g. scripts/soak.sh 60 build-harden
#     OUT=DIR keeps everything there (default $TMPDIR/soak); REUSE=1 keeps the rig, model and
#     recording already there; PORT=N the UDP port of the sampler (default 39547);
#     TRACK_ARGS="..." goes to the track command.
#   Writes OUT/soak.csv (one row a second: t_s, rss_mb, fps, frames, drops, lat_p50_ms,
#   lat_p99_ms, lost, recovered), OUT/soak.png (RSS, fps, latency, the faults marked),
#   OUT/track.json (the track report), OUT/faults.json, OUT/soak.log (the figures and verdict).
#   Exit 0 when every pass criterion holds, 1 when one fails, 2 for bad arguments.
#
# Input: the fixture's scene (fixtures/scenes/apa-ipi-upu.yaml, the one fixtures/apa-ipi-upu.mkv
# was made from) rendered at 30 fps by `mother simulate` (the fixture itself is 25 fps; the
# fake paces by the recorded timestamps), played by fake:REC?faults=… --realtime --loop (paced,
# looping). Rig and model as a user
# makes them, no simulator truth: calibrate on fixtures/calib.mkv, build-model from
# fixtures/corpus.mkv (as scripts/latency.sh). ~1 min of setup on 2 shared cores.
#
# Faults (the fake's grammar, capture/fake_v4l2.hpp; frame indices at 30 fps):
#   periodic: corrupt (2 truncated frames every 5 s), error (a flagged frame every 7 s), gap
#   (sequence +4 every 8 s), eagain (5 in a row every 6 s), eintr (3 every 9 s), empty (every
#   11 s), black (3 black frames every 13 s);
#   once: a 2 s stall at 40 % of the run (≥ 25 s), an unplug of 1.5 s at 70 % (≥ 45 s), which
#   `mother track --reopen` survives by reopening the same spec; the stream's end (end@N) after
#   MINUTES of frames.
# Pass (scripts/soak_plot.py report): RSS growth < 1 % after a warm-up minute, output resumed
# after every fault (no gap between published frames longer than the fault's silence + 1 s,
# the unplug reopened), no stall (no gap > 1 s that no fault explains).
# The machine is shared: note `uptime`'s load average with the figures (printed at the end).
set -euo pipefail
cd "$(dirname "$0")/.."
MINUTES="${1:-}"
if ! [[ "$MINUTES" =~ ^[0-9]+$ ]] || [ "$MINUTES" -lt 1 ]; then
  echo "usage: scripts/soak.sh MINUTES [BUILD_DIR]" >&2
  exit 2
fi
BIN="$(cd "${2:-build}" && pwd)/bin/mother"
OUT="${OUT:-${TMPDIR:-/tmp}/soak}"
PORT="${PORT:-39547}"
FPS=30
PY="${PY:-/usr/bin/python3}"  # Debian's, with python3-matplotlib (scripts/setup.sh)
mkdir -p "$OUT"
have() { [ "${REUSE:-0}" = 1 ] && [ -s "$1" ]; }

have "$OUT/rig.yaml" ||
  "$BIN" calibrate fixtures/calib.mkv --layout fixtures/target.yaml --out "$OUT/rig.yaml" -q \
    >"$OUT/calibrate.log"
have "$OUT/model.yaml" ||
  "$BIN" build-model fixtures/corpus.mkv --rig "$OUT/rig.yaml" \
    --labels fixtures/corpus.labels.yaml --calib-rec fixtures/calib.mkv \
    --layout fixtures/target.yaml --out "$OUT/model.yaml" >"$OUT/model.log" 2>&1
have "$OUT/apa30.mkv" ||
  "$BIN" simulate fixtures/scenes/apa-ipi-upu.yaml --fps $FPS --frames 203 \
    --out "$OUT/apa30.mkv" --quiet

secs=$((MINUTES * 60))
stall=$((secs * 40 / 100)); [ $stall -lt 25 ] && stall=25
unplug=$((secs * 70 / 100)); [ $unplug -lt 45 ] && unplug=45
stall_f=$((stall * FPS)) unplug_f=$(((unplug - 2) * FPS))  # frames: the stall shifts the later
faults="corrupt@150x2/150,error@200/210,gap@230x4/240,eagain@170x5/180,eintr@260x3/270"
faults+=",empty@320/330,black@380x3/390,stall@${stall_f}x2000,unplug@${unplug_f}x1500"
# The stream ends after the run's frames less the stall's and the unplug's silence (~4 s).
faults+=",end@$((secs * FPS - 4 * FPS))"
"$PY" - "$faults" >"$OUT/faults.json" <<'EOF'
import json, re, sys
out = []
for item in sys.argv[1].split(","):
    m = re.fullmatch(r"(\w+)@(\d+)(?:x(\d+))?(?:/(\d+))?", item)
    kind, n, c, p = m.group(1), int(m.group(2)), m.group(3), m.group(4)
    timed = kind in ("stall", "unplug")
    out.append({"kind": kind, "frame": n, "count": 1 if timed else int(c or 1),
                "period": int(p or 0), "ms": int(c or 1000) if timed else 0})
print(json.dumps({"faults": out}, indent=1))
EOF

rm -f "$OUT/track.jsonl" "$OUT/track.json"
echo "soak: $MINUTES min, faults $faults" >&2
echo "soak: load average at start: $(cut -d' ' -f1-3 /proc/loadavg)" | tee "$OUT/soak.log" >&2
# shellcheck disable=SC2086
"$BIN" track --source "fake:$OUT/apa30.mkv?faults=$faults" --realtime --loop --reopen 10 \
  --rig "$OUT/rig.yaml" --model "$OUT/model.yaml" --osc "127.0.0.1:$PORT" --quiet \
  --jsonl "$OUT/track.jsonl" --report "$OUT/track.json" \
  ${TRACK_ARGS:-} >"$OUT/track.log" 2>&1 &
pid=$!
"$PY" scripts/soak_plot.py sample --pid "$pid" --port "$PORT" --jsonl "$OUT/track.jsonl" \
  --csv "$OUT/soak.csv" --publish "$OUT/publish.txt" &
spid=$!
# A hard limit: the run's length + 3 min (a stalled process is a failure, not a hang).
( sleep $((secs + 180)); kill "$pid" 2>/dev/null && echo "soak: killed after the limit" >&2 ) &
lpid=$!
rc=0
wait "$pid" || rc=$?
kill "$lpid" 2>/dev/null || true
wait "$spid" || true
echo "soak: mother track exit $rc; load average at end: $(cut -d' ' -f1-3 /proc/loadavg)" |
  tee -a "$OUT/soak.log" >&2
verdict=0
"$PY" scripts/soak_plot.py report --csv "$OUT/soak.csv" --publish "$OUT/publish.txt" \
  --faults "$OUT/faults.json" --report "$OUT/track.json" --png "$OUT/soak.png" \
  --fps $FPS | tee -a "$OUT/soak.log" || verdict=1
if [ "$rc" != 0 ]; then
  echo "soak: FAIL: mother track exited $rc (see $OUT/track.log)" | tee -a "$OUT/soak.log"
  verdict=1
fi
exit $verdict
