// capture/capture_thread.hpp — runs a FrameSource on its own thread and publishes every frame
// into a latest-wins slot, so the consumer (tracker) always gets the newest frame and the camera
// never waits for it.
//
//   LatestSlot<Frame> slot;
//   CaptureThread cap(std::move(source), &slot);
//   if (Status s = cap.start(); !s.ok()) die(s.message);
//   Frame f;
//   while (!cap.finished() || ...) if (slot.take(&f, 100ms)) track(f);
//   cap.stop();
//   CaptureStats st = cap.stats();   // delivered, driver/consumer drops, corrupt, fps, latency
//
// Pitfalls: the hook (set_frame_hook) runs on the capture thread for every frame before it is
// published (for a recorder that must not drop frames): keep it short or frames queue up in the
// driver. Errors of the source end the thread; they are reported by status(), never thrown.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "capture/frame.hpp"
#include "capture/latest_slot.hpp"
#include "capture/source.hpp"
#include "base/status.hpp"

namespace mother::capture {

using base::Status;  // the one error type of every room (base/status.hpp)

struct CaptureThreadOptions {
  int wait_ms = 100;  // longest single wait in the source, ms (1..1000): how fast stop() reacts
  int stall_ms = 0;   // end with an error if no frame arrives for this long, ms (0 = never)

  bool check(std::string* why) const;
};

struct CaptureStats {
  uint64_t delivered = 0;         // frames published into the slot
  uint64_t driver_dropped = 0;    // frames the driver skipped (sequence gaps)
  uint64_t consumer_dropped = 0;  // frames overwritten before the consumer took them
  uint64_t corrupt = 0;           // frames the source flagged or skipped as corrupt
  double fps = 0;                 // delivered frames per second of wall time since the first
  // Driver timestamp → hand-off into the slot. Only when the source's clock is the host's
  // (V4L2: CLOCK_MONOTONIC, libcamera: CLOCK_BOOTTIME); replays carry recorded timestamps.
  bool latency_valid = false;
  double latency_mean_us = 0;
  double latency_max_us = 0;
};

class CaptureThread {
 public:
  CaptureThread(std::unique_ptr<FrameSource> source, LatestSlot<Frame>* slot,
                CaptureThreadOptions options = {});
  ~CaptureThread();  // stop()s and joins
  CaptureThread(const CaptureThread&) = delete;
  CaptureThread& operator=(const CaptureThread&) = delete;

  void set_frame_hook(std::function<void(const Frame&)> hook);  // before start()
  // Starts the source and the thread.
  Status start();
  // Asks the thread to stop, joins it, stops the source, closes the slot. Idempotent.
  void stop();
  // True once the stream ended (kEnd), failed, or stop() was called.
  bool finished() const { return finished_.load(); }
  // kEnd when the stream ended normally, Ok while running or after stop(), else the error.
  Status status() const;
  CaptureStats stats() const;
  const SourceInfo& info() const { return source_->info(); }

 private:
  void run();
  std::unique_ptr<FrameSource> source_;
  LatestSlot<Frame>* slot_;
  CaptureThreadOptions options_;
  std::function<void(const Frame&)> hook_;
  std::thread thread_;
  std::atomic<bool> stop_requested_{false}, finished_{false};
  bool started_ = false;
  mutable std::mutex mu_;  // guards status_ and stats_
  Status status_;
  CaptureStats stats_;
  int clock_ = -1;  // clockid of the source's timestamps, -1 when not a host clock
};

}  // namespace mother::capture
