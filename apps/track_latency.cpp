#if defined(HAVE_MOTHER_TRACKER)
#include "apps/track_latency.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cerrno>

#include "capture/recording.hpp"

namespace mother::apps {

LatencyClock latency_clock_for(const std::string& kind, bool paced) {
  LatencyClock lc;
  if (kind == "v4l2") {
    lc.clock = CLOCK_MONOTONIC, lc.name = "CLOCK_MONOTONIC";
  } else if (kind == "libcamera") {
    lc.clock = CLOCK_BOOTTIME, lc.name = "CLOCK_BOOTTIME";
  } else if (kind == "fake" && paced) {
    lc.clock = CLOCK_MONOTONIC, lc.name = "CLOCK_MONOTONIC";
  } else if (kind == "fake") {
    lc.reason =
        "fake device not paced (frames made on demand, recorded timestamps): "
        "use --realtime for an arrival time";
  } else {
    lc.reason = kind +
                " source: recorded timestamps, no arrival time (replay it through "
                "the fake device with --realtime: fake:REC.mkv)";
  }
  return lc;
}

nlohmann::json latency_json(const tracker::LatencySummary& s) {
  return {{"n", s.n},     {"p50", s.p50}, {"p95", s.p95},  {"p99", s.p99},
          {"max", s.max}, {"min", s.min}, {"mean", s.mean}};
}

void add_latency_report(const tracker::TrackerLatency& lat, const tracker::TrackerThreadStats& st,
                        const LatencyClock& lc, bool osc, bool live,
                        const capture::CaptureStats& cap, nlohmann::json* rep) {
  nlohmann::json& r = *rep;
  r["dropped_tracking"] = st.dropped_tracking;  // after a steady frame (not the face search's)
  if (live) {
    r["dropped_slot"] = cap.consumer_dropped;  // overwritten in the latest-wins slot
    r["dropped_driver"] = cap.driver_dropped;  // never dequeued (driver / fake device drops)
  }
  nlohmann::json stages = {{"decode", latency_json(lat.decode.summary())},
                           {"fit", latency_json(lat.fit.summary())},
                           {"off_cpu", latency_json(lat.off_cpu.summary())},
                           {"publish", latency_json(lat.publish.summary())}};
  if (lc.clock < 0) {
    r["latency_us"] = nullptr;
    r["latency_tracking_us"] = nullptr;
    r["latency_tracking_beyond_fit_us"] = nullptr;
    if (osc) r["osc_latency_us"] = nullptr;
    r["latency_note"] = lc.reason;
    r["latency_stages_us"] = stages;
    return;
  }
  r["latency_clock"] = lc.name;
  r["latency_us"] = latency_json(lat.total.summary());
  r["latency_tracking_us"] = latency_json(lat.total_tracking.summary());
  r["latency_tracking_beyond_fit_us"] = latency_json(lat.beyond_fit_tracking.summary());
  if (osc) r["osc_latency_us"] = latency_json(lat.sent.summary());
  stages["wait"] = latency_json(lat.wait.summary());
  r["latency_stages_us"] = stages;
}

base::Status set_thread_rt_priority(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  const int err =
      pthread_setschedparam(pthread_self(), priority > 0 ? SCHED_FIFO : SCHED_OTHER, &sp);
  if (err != 0)
    return base::Status::Errno(
        err, "SCHED_FIFO priority " + std::to_string(priority) +
                 (err == EPERM ? " (needs CAP_SYS_NICE or an rtprio limit)" : ""));
  return base::Status::Ok();
}

base::Status recorded_timestamps(const std::string& fake_spec,
                                 std::map<uint64_t, int64_t>* by_sequence) {
  std::string path = fake_spec.rfind("fake:", 0) == 0 ? fake_spec.substr(5) : fake_spec;
  if (const size_t q = path.find('?'); q != std::string::npos) path.resize(q);
  capture::RecordingReader rd;
  base::Status s = rd.open(path);
  if (!s.ok()) return s;
  by_sequence->clear();
  capture::Frame f;
  while ((s = rd.read(&f)).ok()) (*by_sequence)[f.sequence] = f.timestamp_us;
  return s.is_end() ? base::Status::Ok() : s;
}

}  // namespace mother::apps
#endif
