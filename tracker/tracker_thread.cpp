#include "tracker/tracker_thread.hpp"

#include <time.h>

#include <chrono>
#include <exception>

#include "base/clock.hpp"
#include "capture/decode.hpp"

namespace mother::tracker {

TrackerThread::TrackerThread(FrameTracker* tracker) : tracker_(tracker) {}

TrackerThread::~TrackerThread() {
  stop();
  join();
}

void TrackerThread::set_consumer(Consumer c) { consumer_ = std::move(c); }

void TrackerThread::set_on_exit(std::function<void()> f) { on_exit_ = std::move(f); }

void TrackerThread::set_seed_targets(std::map<uint64_t, double> rms_by_sequence) {
  seed_targets_ = std::move(rms_by_sequence);
}

void TrackerThread::set_published_timestamps(std::map<uint64_t, int64_t> timestamp_us_by_sequence) {
  published_ts_ = std::move(timestamp_us_by_sequence);
}

void TrackerThread::start_live(capture::LatestSlot<capture::Frame>* slot, int latency_clock,
                               uint64_t max_frames) {
  clock_ = latency_clock;
  latency_->valid = latency_clock >= 0;
  thread_ = std::thread([=, this] {
    run_live(slot, latency_clock, max_frames);
    if (on_exit_) on_exit_();
  });
}

void TrackerThread::start_replay(capture::FrameSource* source, uint64_t max_frames) {
  clock_ = -1;  // recorded timestamps: no arrival time
  thread_ = std::thread([=, this] {
    run_replay(source, max_frames);
    if (on_exit_) on_exit_();
  });
}

void TrackerThread::stop() { stop_ = true; }

void TrackerThread::join() {
  if (thread_.joinable()) thread_.join();
}

base::Status TrackerThread::status() const {
  std::lock_guard<std::mutex> lock(mu_);
  return status_;
}

TrackerThreadStats TrackerThread::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

TrackerLatency TrackerThread::latency() const {
  std::lock_guard<std::mutex> lock(mu_);
  return *latency_;
}

namespace {
thread_local capture::Decoder tl_decoder;

// Now on a clockid, µs (the driver timestamps' unit); −1 when the clock cannot be read.
int64_t now_us(int clock) {
  timespec ts{};
  if (clock < 0 || clock_gettime(clockid_t(clock), &ts) != 0) return -1;
  return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}
}  // namespace

void TrackerThread::request_reset() { reset_requested_.store(true); }

void TrackerThread::mark_sent() {
  if (clock_ < 0) return;
  const int64_t now = now_us(clock_);
  if (now < 0) return;
  std::lock_guard<std::mutex> lock(mu_);
  latency_->sent.add(now - arrival_us_);
}

void TrackerThread::handle(const capture::Frame& f, int latency_clock) {
  // Stage boundaries on CLOCK_MONOTONIC (they add up to the total), the arrival-based figures
  // on the source's clock; the thread's CPU clock tells the time spent off the CPU.
  // On CLOCK_MONOTONIC sources one reading serves both (then total = wait + decode + fit exactly).
  const bool mono = latency_clock == CLOCK_MONOTONIC;
  const int64_t taken = now_us(CLOCK_MONOTONIC), taken_src = mono ? taken : now_us(latency_clock);
  const double cpu0 = thread_cpu_us();
  const base::Status d = tl_decoder.to_bgr(f, &bgr_);
  const int64_t decoded = now_us(CLOCK_MONOTONIC);
  const double decode_us = double(decoded - taken);
  const double decode_cpu_us = thread_cpu_us() - cpu0;
  if (reset_requested_.exchange(false)) {
    tracker_->reset();
    have_last_ = false;  // a reopened device counts its sequence from 0 again
    last_steady_ = false;
    std::lock_guard<std::mutex> lock(mu_);
    ++stats_.resets;
  }
  uint64_t gap = 0;
  if (have_last_ && f.sequence > last_sequence_ + 1) gap = f.sequence - last_sequence_ - 1;
  have_last_ = true;
  last_sequence_ = f.sequence;
  if (!d.ok() || bgr_.empty()) {
    std::lock_guard<std::mutex> lock(mu_);
    stats_.dropped += gap;
    if (last_steady_) stats_.dropped_tracking += gap;
    ++stats_.decode_failed;
    return;
  }
  if (!seed_targets_.empty()) {
    const auto it = seed_targets_.find(f.sequence);
    tracker_->fitter().set_seed_target(it == seed_targets_.end() ? 0 : it->second);
  }
  tracker_->track(bgr_, &result_);
  const int64_t fitted = now_us(CLOCK_MONOTONIC);
  const int64_t published_src = mono ? fitted : now_us(latency_clock);
  const double busy_cpu_us = thread_cpu_us() - cpu0;
  result_.sequence = f.sequence;
  result_.timestamp_us = f.timestamp_us;
  if (!published_ts_.empty()) {
    const auto it = published_ts_.find(f.sequence);
    if (it != published_ts_.end()) result_.timestamp_us = it->second;
  }
  result_.decode_us = decode_us;
  result_.decode_cpu_us = decode_cpu_us;
  result_.latency_us = published_src >= 0 ? published_src - f.timestamp_us : -1;
  arrival_us_ = f.timestamp_us;
  // Steady: tracked from the previous frame's estimate, itself not lost (not the first frame,
  // nor a re-initialisation with its face search).
  const bool after_steady = last_steady_;
  last_steady_ = stats_.fitted > 0 && result_.status == TrackStatus::kTracking && !last_lost_;
  last_lost_ = result_.status == TrackStatus::kLost;
  {
    std::lock_guard<std::mutex> lock(mu_);
    TrackerLatency& l = *latency_;
    l.decode.add(decoded - taken);
    l.fit.add(fitted - decoded);
    l.off_cpu.add(int64_t(double(fitted - taken) - busy_cpu_us));
    if (published_src >= 0 && taken_src >= 0) {
      l.total.add(result_.latency_us);
      l.wait.add(taken_src - f.timestamp_us);
      if (after_steady) {
        l.total_tracking.add(result_.latency_us);
        l.beyond_fit_tracking.add(result_.latency_us - (fitted - decoded));
      }
    }
    result_.frame = stats_.fitted;
    ++stats_.fitted;
    stats_.dropped += gap;
    if (after_steady) stats_.dropped_tracking += gap;
    if (result_.status == TrackStatus::kLost) ++stats_.lost_frames;
    stats_.fit_us_total += result_.fit_us;
    stats_.decode_us_total += decode_us;
  }
  if (consumer_) {
    consumer_(result_, bgr_);
    const int64_t done = now_us(CLOCK_MONOTONIC);
    std::lock_guard<std::mutex> lock(mu_);
    latency_->publish.add(done - fitted);
  }
}

void TrackerThread::run_live(capture::LatestSlot<capture::Frame>* slot, int clock,
                             uint64_t max_frames) {
  capture::Frame f;
  try {
    while (!stop_) {
      if (!slot->take(&f, std::chrono::milliseconds(100))) {
        if (slot->closed()) break;
        continue;
      }
      handle(f, clock);
      if (max_frames && stats().fitted >= max_frames) break;
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mu_);
    status_ = base::Status::Error(EIO, std::string("tracker thread: ") + e.what());
  }
}

void TrackerThread::run_replay(capture::FrameSource* source, uint64_t max_frames) {
  capture::Frame f;
  try {
    while (!stop_) {
      const base::Status s = source->next(&f, 1000);
      if (s.is_timeout()) continue;
      if (!s.ok()) {
        std::lock_guard<std::mutex> lock(mu_);
        status_ = s;
        break;
      }
      handle(f, -1);
      if (max_frames && stats().fitted >= max_frames) break;
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mu_);
    status_ = base::Status::Error(EIO, std::string("tracker thread: ") + e.what());
  }
}

}  // namespace mother::tracker
