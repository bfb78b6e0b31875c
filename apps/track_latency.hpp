// apps/track_latency.hpp — the latency part of `mother track --report`: which sources have an
// arrival time, the histograms as JSON, and the recorded timestamps a paced fake device hides.
//
//   apps::LatencyClock lc = apps::latency_clock_for(info.kind, paced);   // before start_live
//   trk.start_live(&slot, lc.clock);
//   ...
//   apps::add_latency_report(trk.latency(), lc, osc_used, cap_stats, &rep);
//
// Which sources (latency_clock_for): v4l2 (driver timestamps, CLOCK_MONOTONIC), libcamera
// (CLOCK_BOOTTIME) and the fake V4L2 device when paced (it stamps its delivery time on
// CLOCK_MONOTONIC, like a driver). Recordings (file:, paced or not) and unpaced fake replays
// carry recorded timestamps: no arrival time, so the report has latency_us null and a reason.
// Report keys: latency_us and osc_latency_us {n, p50, p95, p99, max, min, mean} (µs, every
// published frame; osc_latency_us only with --osc), latency_tracking_us (the same on the frames
// after a steady one: without the first frame's face search and what waited behind it),
// latency_stages_us {wait, decode, fit, off_cpu, publish} of the same shape, latency_clock,
// dropped_tracking (drops after a steady frame) and, live, dropped_slot / dropped_driver (what
// `dropped` is made of: latest-wins overwrites, frames the driver or fake device lost).
// Pitfalls: the timestamps map reads the whole recording once (a few MB for the fixtures).
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "base/status.hpp"
#include "capture/capture_thread.hpp"
#include "tracker/latency.hpp"
#include "tracker/tracker_thread.hpp"

namespace mother::apps {

struct LatencyClock {
  int clock = -1;      // clockid of the source's timestamps, −1: none (recorded timestamps)
  std::string name;    // "CLOCK_MONOTONIC", "CLOCK_BOOTTIME", or ""
  std::string reason;  // why there is no latency (clock −1)
};
// `kind`: SourceInfo::kind; `paced`: the source delivers frames like a camera (--realtime).
LatencyClock latency_clock_for(const std::string& kind, bool paced);

// {n, p50, p95, p99, max, min, mean}, µs.
nlohmann::json latency_json(const tracker::LatencySummary& s);

// Adds the keys above to *rep. `live`: the capture thread ran (cap holds its counters).
void add_latency_report(const tracker::TrackerLatency& lat, const tracker::TrackerThreadStats& st,
                        const LatencyClock& lc, bool osc, bool live,
                        const capture::CaptureStats& cap, nlohmann::json* rep);

// This thread's scheduling: 1..99 SCHED_FIFO at that priority, 0 back to SCHED_OTHER. Threads
// started afterwards inherit it (glibc's default PTHREAD_INHERIT_SCHED): `mother track
// --rt-priority` raises the main thread while it starts the capture and tracker threads, then
// lowers it again (the window and its GL threads stay normal). EPERM without CAP_SYS_NICE or an
// rtprio limit (limits.conf). Pitfall: a SCHED_FIFO thread that never blocks starves its core
// (the kernel's RT throttling leaves others 5 %): only for threads that wait for frames.
base::Status set_thread_rt_priority(int priority);

// For "fake:PATH[?...]": the recording's timestamp per sequence (the paced fake device stamps
// its delivery time instead; these keep the outputs on the recording's clock). Errors name PATH.
base::Status recorded_timestamps(const std::string& fake_spec,
                                 std::map<uint64_t, int64_t>* by_sequence);

}  // namespace mother::apps
