#!/usr/bin/env python3
"""The soak's sampler and judge (scripts/soak.sh runs both; see there).

  soak_plot.py sample --pid PID --port PORT --jsonl FILE --csv OUT.csv --publish OUT.txt
      While `mother track` (PID) runs: receives its VMC/OSC bundles on 127.0.0.1:PORT (one per
      published frame: the exact publication times, unlike the buffered JSONL), reads the new
      lines of its JSONL, and once a second appends a row to the CSV:
        t_s, rss_mb (VmRSS from /proc/PID/status), fps (bundles in that second), frames (total),
        drops (sequence gaps in that second's results), lat_p50_ms, lat_p99_ms (latency_us of
        that second's results), lost, recovered (results with that status).
      Writes every publication time (s since the sampler started) to --publish at the end.
  soak_plot.py report --csv OUT.csv --publish OUT.txt --faults FAULTS.json --png OUT.png
      [--warmup-s 60] [--fps 30] [--report track.json]
      Draws RSS, fps and latency over time with the faults marked, prints the figures and the
      pass criteria, exits 0 when all pass, 1 otherwise:
        - RSS growth < 1 % after the warm-up (median of the last W s against the median of the
          W s after the warm-up, W = min(60, (run - warm-up) / 2));
        - recovery after every fault: no gap between published frames longer than the fault's
          own silence + 1 s (stall, unplug: their time; the others: none), frames published
          after the last fault, and every unplug reopened (report's reopens);
        - no stall: no gap longer than 1 s that no fault explains.
      FAULTS.json: {"t0_frame_s": ..., "faults": [{"kind", "frame", "count", "period", "ms"}]}
      (frame indices of the fake's stream at --fps; the wall time of frame N is estimated as the
      first publication + N / fps + the silences of the stalls and unplugs before it).

Pitfall: the times of the faults are estimates from the fake's schedule (±0.3 s); a gap is
matched to a fault that starts within 1.5 s of it.
"""
import argparse
import json
import os
import select
import socket
import statistics
import sys
import time


def rss_mb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def percentile(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]


def sample(a):
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", a.port))
    sock.setblocking(False)
    t_start = time.monotonic()
    publish = []
    jsonl_pos, partial = 0, b""
    last_seq = None
    out = open(a.csv, "w")
    out.write("t_s,rss_mb,fps,frames,drops,lat_p50_ms,lat_p99_ms,lost,recovered\n")
    next_row = t_start + 1.0
    sec_pub = 0
    while True:
        now = time.monotonic()
        r, _, _ = select.select([sock], [], [], max(0.0, min(0.05, next_row - now)))
        if r:
            while True:
                try:
                    sock.recv(65536)
                except BlockingIOError:
                    break
                publish.append(time.monotonic() - t_start)
                sec_pub += 1
        if time.monotonic() < next_row:
            continue
        lat, lost, rec, drops = [], 0, 0, 0
        try:
            with open(a.jsonl, "rb") as f:
                f.seek(jsonl_pos)
                chunk = f.read()
                jsonl_pos += len(chunk)
        except OSError:
            chunk = b""
        lines = (partial + chunk).split(b"\n")
        partial = lines.pop()
        for line in lines:
            if not line.strip():
                continue
            j = json.loads(line)
            if j.get("latency_us", -1) >= 0:
                lat.append(j["latency_us"] / 1000.0)
            lost += j["status"] == "lost"
            rec += j["status"] == "recovered"
            if last_seq is not None and j["sequence"] > last_seq + 1:
                drops += j["sequence"] - last_seq - 1
            last_seq = j["sequence"]
        rss = rss_mb(a.pid)
        t = next_row - t_start
        out.write(f"{t:.0f},{rss if rss is not None else float('nan'):.2f},{sec_pub},"
                  f"{len(publish)},{drops},{percentile(lat, 0.5):.3f},"
                  f"{percentile(lat, 0.99):.3f},{lost},{rec}\n")
        out.flush()
        sec_pub = 0
        next_row += 1.0
        if rss is None:  # the process ended
            break
    out.close()
    with open(a.publish, "w") as f:
        f.write("\n".join(f"{t:.4f}" for t in publish) + "\n")


def read_csv(path):
    rows = []
    with open(path) as f:
        head = f.readline().strip().split(",")
        for line in f:
            v = line.strip().split(",")
            if len(v) == len(head):
                rows.append({k: float(x) for k, x in zip(head, v)})
    return rows


def report(a):
    rows = read_csv(a.csv)
    publish = [float(x) for x in open(a.publish).read().split()]
    spec = json.load(open(a.faults))
    track = json.load(open(a.report)) if a.report and os.path.exists(a.report) else {}
    ok = True
    if len(publish) < 2 or not rows:
        print("soak: FAIL: nothing was published")
        return 1
    t_first = publish[0]
    run_s = publish[-1]

    # Estimated wall time of each fault occurrence (see the module comment).
    silences = sorted((f["frame"], f["ms"] / 1000.0) for f in spec["faults"]
                      if f["kind"] in ("stall", "unplug"))
    lost_s = track.get("reopen_lost_s", 0.0)

    def wall(frame):
        t = t_first + frame / a.fps
        for n, s in silences:
            if frame > n:
                t += s
        return t

    events = []  # (t, kind, silence_s)
    last_frame = int((run_s - t_first) * a.fps)
    for f in spec["faults"]:
        if f["kind"] == "end":
            continue
        n = f["frame"]
        while n <= last_frame:
            events.append((wall(n), f["kind"], f["ms"] / 1000.0 if f["kind"] in
                           ("stall", "unplug") else 0.0))
            if not f["period"]:
                break
            n += f["period"]
    events.sort()

    # Gaps between published frames, each matched with the faults near it.
    gaps = [(publish[i - 1], publish[i] - publish[i - 1]) for i in range(1, len(publish))]
    long_gaps = [(t, g) for t, g in gaps if g > 1.0]
    unexplained, too_slow = [], []
    for t, g in long_gaps:
        near = [e for e in events if t - 1.5 <= e[0] <= t + g + 1.5 and e[2] > 0]
        if not near:
            unexplained.append((t, g))
        elif g > max(e[2] for e in near) + 1.0:
            too_slow.append((t, g, near))
    print("soak: figures")
    print(f"  run {run_s:.0f} s, {len(publish)} frames published "
          f"({len(publish) / max(run_s - t_first, 1e-9):.2f} fps mean)")
    # Per long fault: the gap it made and the recovery (gap − the fault's own silence).
    for t, kind, s in events:
        if s <= 0:
            continue
        near = [(gt, g) for gt, g in gaps if gt - 1.5 <= t <= gt + g + 1.5]
        worst = max(near, key=lambda x: x[1]) if near else (t, 0.0)
        print(f"  {kind} at {t:.1f} s ({s:.1f} s silent): longest gap {worst[1]:.2f} s at "
              f"{worst[0]:.1f} s, recovery {worst[1] - s:+.2f} s beyond the fault")
        if worst[1] > s + 1.0:
            ok = False
    # Per periodic kind: the worst publication gap in [t − 0.5, t + 2] s of an occurrence, not
    # counting the gaps of a stall or an unplug (reported above).
    long_t = [e[0] for e in events if e[2] > 0]

    def by_long_fault(gt, g):
        return any(gt - 1.5 <= t <= gt + g + 1.5 for t in long_t)

    gaps_short = [(gt, g) for gt, g in gaps if not by_long_fault(gt, g)]
    kinds = sorted({e[1] for e in events if e[2] == 0})
    for k in kinds:
        ts = [e[0] for e in events if e[1] == k]
        worst = []
        j = 0
        for t in ts:
            while j < len(gaps_short) and gaps_short[j][0] + gaps_short[j][1] < t - 0.5:
                j += 1
            w = 0.0
            i = j
            while i < len(gaps_short) and gaps_short[i][0] < t + 2.0:
                w = max(w, gaps_short[i][1])
                i += 1
            worst.append(w)
        print(f"  {k}: {len(ts)} occurrences, publication gap around them median "
              f"{statistics.median(worst) * 1000:.0f} ms, max {max(worst) * 1000:.0f} ms")

    # Memory.
    warm = a.warmup_s
    span = rows[-1]["t_s"] - warm
    w = min(60.0, span / 2)
    growth = float("nan")
    if w >= 5:
        base = statistics.median(r["rss_mb"] for r in rows if warm <= r["t_s"] < warm + w)
        end = statistics.median(r["rss_mb"] for r in rows if r["t_s"] > rows[-1]["t_s"] - w - 1
                                and r["rss_mb"] == r["rss_mb"])
        growth = (end - base) / base * 100
        pts = [(r["t_s"], r["rss_mb"]) for r in rows
               if r["t_s"] >= warm and r["rss_mb"] == r["rss_mb"]]
        mt = statistics.fmean(t for t, _ in pts)
        mr = statistics.fmean(m for _, m in pts)
        den = sum((t - mt) ** 2 for t, _ in pts)
        slope = sum((t - mt) * (m - mr) for t, m in pts) / den * 3600 if den > 0 else 0.0
        print(f"  RSS {rows[0]['rss_mb']:.1f} MB at start, {base:.1f} MB after the warm-up "
              f"({warm:.0f} s), {end:.1f} MB at the end: growth {growth:+.2f} %, max "
              f"{max(r['rss_mb'] for r in rows if r['rss_mb'] == r['rss_mb']):.1f} MB, "
              f"trend {slope:+.2f} MB/h (least squares after the warm-up)")
    else:
        print("  RSS: run too short for a growth figure after the warm-up")
    steady = [r for r in rows if r["t_s"] >= warm and r["fps"] > 0]
    if steady:
        fps = [r["fps"] for r in steady]
        print(f"  fps after the warm-up: median {statistics.median(fps):.0f}, min {min(fps):.0f}")
    print(f"  drops (sequence gaps, gap faults included): {sum(r['drops'] for r in rows):.0f}; "
          f"lost {sum(r['lost'] for r in rows):.0f}, recovered "
          f"{sum(r['recovered'] for r in rows):.0f}")
    if "latency_us" in track and isinstance(track["latency_us"], dict):
        lt = track["latency_us"]
        print(f"  latency (whole run, track report): p50 {lt['p50'] / 1000:.2f} ms, p99 "
              f"{lt['p99'] / 1000:.2f} ms, max {lt['max'] / 1000:.1f} ms; dropped "
              f"{track.get('dropped', 0)} (slot {track.get('dropped_slot', 0)}, driver "
              f"{track.get('dropped_driver', 0)}), decode failed "
              f"{track.get('decode_failed', 0)}, reopens {track.get('reopens', 0)} "
              f"({track.get('reopen_lost_s', 0):.2f} s without frames)")

    print("soak: pass criteria")
    crit = []
    crit.append(("RSS growth < 1 % after the warm-up", growth == growth and growth < 1.0))
    n_unplug = sum(1 for e in events if e[1] == "unplug")
    crit.append(("every unplug reopened (reopens = %d)" % n_unplug,
                 track.get("reopens", -1) == n_unplug))
    if "tracker_resets" in track:  # the first frame after each reopen re-initialised
        crit.append(("the tracker re-initialised after every reopen (resets = %d)"
                     % track["tracker_resets"], track["tracker_resets"] == n_unplug))
    last_fault = max((e[0] for e in events if e[2] > 0), default=0)  # the last long one
    crit.append(("output resumed after every fault (no gap > fault + 1 s; frames after the last)",
                 not too_slow and publish[-1] > last_fault + 1 and ok))
    crit.append(("no stall (no unexplained gap > 1 s)", not unexplained))
    for t, g in unexplained:
        print(f"  unexplained gap {g:.2f} s at {t:.1f} s")
    for t, g, near in too_slow:
        print(f"  gap {g:.2f} s at {t:.1f} s, longer than its fault + 1 s ({near[0][1]})")
    for name, good in crit:
        print(f"  {'PASS' if good else 'FAIL'}  {name}")
    all_ok = all(g for _, g in crit)

    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        t = [r["t_s"] / 60 for r in rows]
        fig, ax = plt.subplots(3, 1, figsize=(12, 8), sharex=True)
        ax[0].plot(t, [r["rss_mb"] for r in rows], color="tab:blue")
        ax[0].set_ylabel("RSS (MB)")
        ax[0].axvline(warm / 60, color="grey", ls=":", lw=1)
        ax[1].plot(t, [r["fps"] for r in rows], color="tab:green", lw=0.7)
        ax[1].set_ylabel("published fps")
        ax[2].plot(t, [r["lat_p50_ms"] for r in rows], lw=0.7, label="p50")
        ax[2].plot(t, [r["lat_p99_ms"] for r in rows], lw=0.7, label="p99")
        ax[2].set_yscale("log")
        ax[2].set_ylabel("latency per second (ms)")
        ax[2].set_xlabel("minutes")
        ax[2].legend(loc="upper right")
        colors = {"stall": "red", "unplug": "purple"}
        for et, kind, s in events:
            if s > 0:
                for x in ax:
                    x.axvline(et / 60, color=colors.get(kind, "k"), lw=1.2, alpha=0.8)
                ax[0].text(et / 60, ax[0].get_ylim()[1], f" {kind}", color=colors.get(kind, "k"),
                           va="top", fontsize=8)
        # The periodic faults as a rug under the fps.
        kinds_all = sorted({e[1] for e in events if e[2] == 0})
        lo = 0
        for i, k in enumerate(kinds_all):
            ts = [e[0] / 60 for e in events if e[1] == k]
            ax[1].plot(ts, [lo - 1 - 1.2 * i] * len(ts), "|", ms=4, label=k)
        ax[1].legend(loc="lower left", fontsize=7, ncol=len(kinds_all) or 1)
        fig.suptitle(f"soak: mother track on a paced fake device, {run_s / 60:.0f} min — "
                     f"{'PASS' if all_ok else 'FAIL'}"
                     + (f", RSS growth {growth:+.2f} %" if growth == growth else ""))
        fig.tight_layout()
        fig.savefig(a.png, dpi=90)
        print(f"soak: wrote {a.png}")
    print(f"soak: {'PASS' if all_ok else 'FAIL'}")
    return 0 if all_ok else 1


def main():
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("sample")
    s.add_argument("--pid", type=int, required=True)
    s.add_argument("--port", type=int, required=True)
    s.add_argument("--jsonl", required=True)
    s.add_argument("--csv", required=True)
    s.add_argument("--publish", required=True)
    r = sub.add_parser("report")
    r.add_argument("--csv", required=True)
    r.add_argument("--publish", required=True)
    r.add_argument("--faults", required=True)
    r.add_argument("--report")
    r.add_argument("--png")
    r.add_argument("--warmup-s", type=float, default=60)
    r.add_argument("--fps", type=float, default=30)
    a = p.parse_args()
    return sample(a) if a.cmd == "sample" else report(a)


if __name__ == "__main__":
    sys.exit(main() or 0)
