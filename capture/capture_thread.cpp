#include "capture/capture_thread.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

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
  if (!(reopen_s >= 0 && reopen_s <= 3600)) {  // NaN too
    if (why) *why = "capture thread: reopen_s must be in 0..3600 s";
    return false;
  }
  if (reopen_interval_ms < 10 || reopen_interval_ms > 10000) {
    if (why) *why = "capture thread: reopen_interval_ms must be in 10..10000";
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
    : source_(std::move(source)), info_(source_->info()), slot_(slot), options_(options) {
  const std::string& kind = info_.kind;
  if (kind == "v4l2") clock_ = CLOCK_MONOTONIC;
  if (kind == "libcamera") clock_ = CLOCK_BOOTTIME;
}

CaptureThread::~CaptureThread() { stop(); }

void CaptureThread::set_frame_hook(std::function<void(const Frame&)> hook) {
  hook_ = std::move(hook);
}

void CaptureThread::set_reopener(Reopener reopener) { reopener_ = std::move(reopener); }

void CaptureThread::set_reopen_hook(std::function<void()> hook) { reopen_hook_ = std::move(hook); }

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
    if (source_) source_->stop();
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

void CaptureThread::add_source_counts() {
  const SourceStats ss = source_->stats();
  base_.driver_dropped += ss.driver_dropped;
  base_.corrupt += ss.corrupt;
}

Status CaptureThread::reopen(const Status& why) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::duration<double>(options_.reopen_s);
  {
    std::lock_guard<std::mutex> lock(mu_);
    add_source_counts();
  }
  source_->stop();
  source_.reset();  // closes the dead fd: the node can come back, the new fd is another
  Status last = why;
  int attempts = 0;
  while (!stop_requested_) {
    // Sleep in wait_ms steps, so that stop() is answered as fast as during capture.
    const auto wake = Clock::now() + std::chrono::milliseconds(options_.reopen_interval_ms);
    while (!stop_requested_ && Clock::now() < wake)
      std::this_thread::sleep_for(std::min<Clock::duration>(
          wake - Clock::now(), std::chrono::milliseconds(options_.wait_ms)));
    if (stop_requested_) break;
    ++attempts;
    std::unique_ptr<FrameSource> src;
    Status s = reopener_(&src);
    if (s.ok()) {
      const SourceInfo& in = src->info();
      if (in.fourcc != info_.fourcc || in.width != info_.width || in.height != info_.height)
        return Status::Error(
            EIO, info_.name + ": came back as " + fourcc_to_string(in.fourcc) + " " +
                     std::to_string(in.width) + "x" + std::to_string(in.height) + ", not " +
                     fourcc_to_string(info_.fourcc) + " " + std::to_string(info_.width) + "x" +
                     std::to_string(info_.height));
      s = src->start();
      if (s.ok()) {
        source_ = std::move(src);
        std::lock_guard<std::mutex> lock(mu_);
        ++stats_.reopens;
        return Status::Ok();
      }
    }
    last = s;
    if (Clock::now() >= deadline) {
      char secs[32];
      std::snprintf(secs, sizeof secs, "%.1f",
                    std::chrono::duration<double>(Clock::now() - t0).count());
      return Status::Error(ENODEV, why.message + "; not back after " + std::to_string(attempts) +
                                       " reopen attempt(s) in " + secs +
                                       " s (last: " + last.message + ")");
    }
  }
  return Status::Ok();  // stop() asked: no source, nothing more to publish
}

void CaptureThread::run() {
  using Clock = std::chrono::steady_clock;
  Frame frame;
  Clock::time_point first{}, last_frame = Clock::now(), lost_at{};
  bool lost = false;  // a reopen happened; its time counts until the next frame
  double latency_sum = 0;
  Status end;
  while (!stop_requested_) {
    Status s = source_->next(&frame, options_.wait_ms);
    if (s.is_timeout()) {
      auto idle = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - last_frame);
      if (options_.stall_ms > 0 && idle.count() > options_.stall_ms) {
        end = Status::Error(ETIMEDOUT,
                            info_.name + ": no frame for " + std::to_string(idle.count()) + " ms");
        break;
      }
      continue;
    }
    if (!s.ok() && s.code == ENODEV && reopener_ && options_.reopen_s > 0) {
      if (!lost) lost_at = Clock::now();
      lost = true;
      end = reopen(s);
      if (!end.ok() || !source_) break;  // gave up, or stop() was asked
      last_frame = Clock::now();         // the stall clock starts again with the new device
      if (reopen_hook_) reopen_hook_();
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
    stats_.driver_dropped = base_.driver_dropped + ss.driver_dropped;
    stats_.corrupt = base_.corrupt + ss.corrupt;
    if (lost) {
      stats_.reopen_lost_s += std::chrono::duration<double>(last_frame - lost_at).count();
      lost = false;
    }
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
    std::lock_guard<std::mutex> lock(mu_);
    status_ = end;
    if (source_) {  // counts from the last, frameless calls too
      const SourceStats ss = source_->stats();
      stats_.driver_dropped = base_.driver_dropped + ss.driver_dropped;
      stats_.corrupt = base_.corrupt + ss.corrupt;
    } else {
      stats_.driver_dropped = base_.driver_dropped;
      stats_.corrupt = base_.corrupt;
    }
    if (lost) stats_.reopen_lost_s += std::chrono::duration<double>(Clock::now() - lost_at).count();
  }
  finished_ = true;
  slot_->close();
}

}  // namespace mother::capture
