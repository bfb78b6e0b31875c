#include "capture/capture_thread.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>

namespace mother::capture {

bool CaptureThreadOptions::check(std::string* why) const {
  if (wait_ms < 1 || wait_ms > 1000) {
    if (why) *why = "capture thread: wait_ms must be in 1..1000";
    return false;
  }
  if (stall_ms < 0) {
    if (why) *why = "capture thread: stall_ms must be >= 0";
    return false;
  }
  return true;
}

namespace {

int64_t now_us(int clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

}  // namespace

CaptureThread::CaptureThread(std::unique_ptr<FrameSource> source, LatestSlot<Frame>* slot,
                             CaptureThreadOptions options)
    : source_(std::move(source)), slot_(slot), options_(options) {
  const std::string& kind = source_->info().kind;
  if (kind == "v4l2") clock_ = CLOCK_MONOTONIC;
  if (kind == "libcamera") clock_ = CLOCK_BOOTTIME;
}

CaptureThread::~CaptureThread() { stop(); }

void CaptureThread::set_frame_hook(std::function<void(const Frame&)> hook) {
  hook_ = std::move(hook);
}

Status CaptureThread::start() {
  std::string why;
  if (!options_.check(&why)) return Status::Error(Status::kBadInput, why);
  if (started_) return Status::Error(EINVAL, "capture thread: already started");
  Status s = source_->start();
  if (!s.ok()) return s;
  started_ = true;
  thread_ = std::thread([this] { run(); });
  return Status::Ok();
}

void CaptureThread::stop() {
  stop_requested_ = true;
  if (thread_.joinable()) thread_.join();
  if (started_) {
    source_->stop();
    started_ = false;
  }
  finished_ = true;
  if (slot_) slot_->close();
}

Status CaptureThread::status() const {
  std::lock_guard<std::mutex> lock(mu_);
  return status_;
}

CaptureStats CaptureThread::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  // Source counters are copied by the capture thread (sources are single-threaded: reading
  // them here while next() runs would race).
  CaptureStats st = stats_;
  st.consumer_dropped = slot_ ? slot_->overwritten() : 0;
  return st;
}

void CaptureThread::run() {
  using Clock = std::chrono::steady_clock;
  Frame frame;
  Clock::time_point first{}, last_frame = Clock::now();
  double latency_sum = 0;
  Status end;
  while (!stop_requested_) {
    Status s = source_->next(&frame, options_.wait_ms);
    if (s.is_timeout()) {
      auto idle = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - last_frame);
      if (options_.stall_ms > 0 && idle.count() > options_.stall_ms) {
        end = Status::Error(ETIMEDOUT, source_->info().name + ": no frame for " +
                                           std::to_string(idle.count()) + " ms");
        break;
      }
      continue;
    }
    if (!s.ok()) {
      end = s;
      break;
    }
    last_frame = Clock::now();
    if (hook_) hook_(frame);
    const int64_t ts = frame.timestamp_us;
    const SourceStats ss = source_->stats();
    slot_->put(&frame);
    std::lock_guard<std::mutex> lock(mu_);
    stats_.driver_dropped = ss.driver_dropped;
    stats_.corrupt = ss.corrupt;
    if (stats_.delivered == 0) first = last_frame;
    ++stats_.delivered;
    double secs = std::chrono::duration<double>(Clock::now() - first).count();
    if (stats_.delivered > 1 && secs > 0) stats_.fps = (stats_.delivered - 1) / secs;
    if (clock_ >= 0) {
      double lat = double(now_us(clock_) - ts);
      stats_.latency_valid = true;
      latency_sum += lat;
      stats_.latency_mean_us = latency_sum / double(stats_.delivered);
      stats_.latency_max_us = std::max(stats_.latency_max_us, lat);
    }
  }
  {
    const SourceStats ss = source_->stats();  // counts from the last, frameless calls too
    std::lock_guard<std::mutex> lock(mu_);
    status_ = end;
    stats_.driver_dropped = ss.driver_dropped;
    stats_.corrupt = ss.corrupt;
  }
  finished_ = true;
  slot_->close();
}

}  // namespace mother::capture
