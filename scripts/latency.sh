#!/usr/bin/env bash
# Glass-to-parameters latency (issue 27, "Latency"): `mother track --realtime` through the fake
# V4L2 device (fake:REC.mkv, paced: it stamps each buffer with its delivery time on
# CLOCK_MONOTONIC, like a driver), at 30 and 60 fps, without and with --view (the GL avatar
# window, under Xvfb: llvmpipe, software GL), at normal priority and with --rt-priority (the
# capture and tracker threads SCHED_FIFO). Prints one table from the reports: latency
# (arrival → parameters published) p50/p95/p99/max over every frame, p99 on the tracking frames
# (not the first frame's face search), what is beyond the fit there (wait + decode + hand-off:
# the issue's goal is p99 ≤ 2 ms + the fit), the fit, the slot wait, the time the tracker
# thread was off the CPU, the outputs, OSC, drops (all / while tracking; goal 0 at 60 fps), and
# the process's CPU time over the run (user + system, every thread: with --view, the window's
# and llvmpipe's too).
#
# Recordings: `mother simulate fixtures/scenes/apa-ipi-upu.yaml --fps F` renders the fixture's
# scene (6.76 s of [apa] [ipi] [upu]) at 30 and at 60 fps — real 30 and 60 fps recordings (the
# fake device paces by the recorded timestamps; it has no rate of its own). Rig and model as a
# user makes them (scripts/track-figures.sh): calibrated on fixtures/calib.mkv, the model built
# from fixtures/corpus.mkv.
# Usage: scripts/latency.sh [BUILD_DIR]   (default build)
#   OUT=DIR keeps everything there (default $TMPDIR/latency); REUSE=1 keeps the rig, model and
#   recordings already there; FPS="30 60", VIEWS="off on", PRIOS="0 20" (0: normal, N: SCHED_FIFO
#   N; needs CAP_SYS_NICE — denied shows as "denied"); TRACK_ARGS="..." goes to every track.
# Takes ~1.5 min for rig + model + recordings, then ~8 s per run (2 shared cores).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="$(cd "${1:-build}" && pwd)/bin/mother"
OUT="${OUT:-${TMPDIR:-/tmp}/latency}"
FPS="${FPS:-30 60}"
VIEWS="${VIEWS:-off on}"
PRIOS="${PRIOS:-0 20}"
mkdir -p "$OUT"
have() { [ "${REUSE:-0}" = 1 ] && [ -s "$1" ]; }

have "$OUT/rig.yaml" ||
  "$BIN" calibrate fixtures/calib.mkv --layout fixtures/target.yaml --out "$OUT/rig.yaml" -q \
    >"$OUT/calibrate.log"
have "$OUT/model.yaml" ||
  "$BIN" build-model fixtures/corpus.mkv --rig "$OUT/rig.yaml" \
    --labels fixtures/corpus.labels.yaml --calib-rec fixtures/calib.mkv \
    --layout fixtures/target.yaml --out "$OUT/model.yaml" >"$OUT/model.log" 2>&1
for f in $FPS; do
  frames=$(((676 * f + 50) / 100))  # the scene's 6.76 s
  have "$OUT/apa$f.mkv" ||
    "$BIN" simulate fixtures/scenes/apa-ipi-upu.yaml --fps "$f" --frames "$frames" \
      --out "$OUT/apa$f.mkv" --quiet
done

runs=()
for f in $FPS; do
  for v in $VIEWS; do
    for p in $PRIOS; do
      name="fps$f.view-$v.prio$p"
      runs+=("$name")
      args=(track --source "fake:$OUT/apa$f.mkv" --realtime --rig "$OUT/rig.yaml"
        --model "$OUT/model.yaml" --osc 127.0.0.1:39541 --quiet --report "$OUT/$name.json")
      [ "$p" != 0 ] && args+=(--rt-priority "$p")
      echo "=== $name" >&2
      if [ "$v" = on ]; then
        # shellcheck disable=SC2086
        xvfb-run -a /usr/bin/time -f "%U %S %e" -o "$OUT/$name.time" \
          "$BIN" "${args[@]}" --view --close-at-end ${TRACK_ARGS:-} >"$OUT/$name.log" 2>&1
      else
        # shellcheck disable=SC2086
        /usr/bin/time -f "%U %S %e" -o "$OUT/$name.time" \
          "$BIN" "${args[@]}" ${TRACK_ARGS:-} >"$OUT/$name.log" 2>&1
      fi
    done
  done
done

python3 - "$OUT" "${runs[@]}" <<'PY'
import json, sys
out, runs = sys.argv[1], sys.argv[2:]
ms = lambda us: "%.2f" % (us / 1000.0)
hdr = ("fps view prio frames | p50 p95 p99 max | trk_p99 beyond_fit_p99 | fit_p50 fit_p99 | "
       "wait_p99 offcpu_p99 publish_p99 osc_p99 | drops trk_drops | cpu_s wall_s | goal")
print("latency, ms (arrival on the fake device -> parameters published); load: "
      + open("/proc/loadavg").read().split()[0])
print(hdr)
for name in runs:
    r = json.load(open("%s/%s.json" % (out, name)))
    fps, view, prio = name.split(".")
    fps, view, prio = fps[3:], view[5:], prio[4:]
    if prio != "0" and r.get("rt_priority", 0) == 0:
        prio += "(denied)"
    l, t, b = r["latency_us"], r["latency_tracking_us"], r["latency_tracking_beyond_fit_us"]
    s, o = r["latency_stages_us"], r["osc_latency_us"]
    # The goal: p99 <= 2 ms + the fit (on the tracking frames), no drops while tracking at 60.
    try:  # the process's CPU (user + system) and wall time, s
        u, sy, wall = (float(x) for x in open("%s/%s.time" % (out, name)).read().split()[-3:])
        cpu = "%.2f %.2f" % (u + sy, wall)
    except (OSError, ValueError):
        cpu = "- -"
    ok = b["p99"] <= 2000 and (fps != "60" or r["dropped_tracking"] == 0)
    why = [] if ok else (["beyond_fit"] if b["p99"] > 2000 else []) + \
        (["drops"] if fps == "60" and r["dropped_tracking"] else [])
    print("%s %s %s %d | %s %s %s %s | %s %s | %s %s | %s %s %s %s | %d %d | %s | %s" % (
        fps, view, prio, r["frames"], ms(l["p50"]), ms(l["p95"]), ms(l["p99"]), ms(l["max"]),
        ms(t["p99"]), ms(b["p99"]), ms(s["fit"]["p50"]), ms(s["fit"]["p99"]),
        ms(s["wait"]["p99"]), ms(s["off_cpu"]["p99"]), ms(s["publish"]["p99"]), ms(o["p99"]),
        r["dropped"], r["dropped_tracking"], cpu, "ok" if ok else "MISS " + ",".join(why)))
PY
