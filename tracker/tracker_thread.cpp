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

void TrackerThread::start_live(capture::LatestSlot<capture::Frame>* slot, int latency_clock,
                               uint64_t max_frames) {
  thread_ = std::thread([=, this] {
    run_live(slot, latency_clock, max_frames);
    if (on_exit_) on_exit_();
  });
}

void TrackerThread::start_replay(capture::FrameSource* source, uint64_t max_frames) {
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

namespace {
thread_local capture::Decoder tl_decoder;
}

void TrackerThread::handle(const capture::Frame& f, int latency_clock) {
  const base::Stopwatch wall;
  const double cpu0 = thread_cpu_us();
  const base::Status d = tl_decoder.to_bgr(f, &bgr_);
  const double decode_us = wall.elapsed_us();
  const double decode_cpu_us = thread_cpu_us() - cpu0;
  uint64_t gap = 0;
  if (have_last_ && f.sequence > last_sequence_ + 1) gap = f.sequence - last_sequence_ - 1;
  have_last_ = true;
  last_sequence_ = f.sequence;
  if (!d.ok() || bgr_.empty()) {
    std::lock_guard<std::mutex> lock(mu_);
    stats_.dropped += gap;
    ++stats_.decode_failed;
    return;
  }
  if (!seed_targets_.empty()) {
    const auto it = seed_targets_.find(f.sequence);
    tracker_->fitter().set_seed_target(it == seed_targets_.end() ? 0 : it->second);
  }
  tracker_->track(bgr_, &result_);
  result_.sequence = f.sequence;
  result_.timestamp_us = f.timestamp_us;
  result_.decode_us = decode_us;
  result_.decode_cpu_us = decode_cpu_us;
  result_.latency_us = -1;
  if (latency_clock >= 0) {
    timespec ts{};
    if (clock_gettime(clockid_t(latency_clock), &ts) == 0)
      result_.latency_us = int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000 - f.timestamp_us;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    result_.frame = stats_.fitted;
    ++stats_.fitted;
    stats_.dropped += gap;
    if (result_.status == TrackStatus::kLost) ++stats_.lost_frames;
    stats_.fit_us_total += result_.fit_us;
    stats_.decode_us_total += decode_us;
  }
  if (consumer_) consumer_(result_, bgr_);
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
