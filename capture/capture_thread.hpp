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
// A camera unplugged (the source fails with ENODEV) need not end the stream: give the thread a
// way to open the same device again and it closes the dead source and retries every
// reopen_interval_ms for up to reopen_s, then goes on publishing (the consumer sees a pause):
//   cap.set_reopener([spec, opt](std::unique_ptr<FrameSource>* out) {
//     return open_source(spec, opt, out);
//   });
//   // stats().reopens, stats().reopen_lost_s; reopen_s = 0 (or no reopener): ENODEV ends it.
//
// Pitfalls: the hook (set_frame_hook) runs on the capture thread for every frame before it is
// published (for a recorder that must not drop frames): keep it short or frames queue up in the
// driver. Errors of the source end the thread; they are reported by status(), never thrown.
// The device that comes back must deliver the same format and size (else the thread ends with
// EIO); its counters start again, the stats add them up. Frames in flight when the device
// vanished are lost: the driver's sequence restarts or jumps, so a consumer counting gaps
// should not count across a reopen (stats().reopens tells it one happened). The hook set by
// set_reopen_hook runs on the capture thread after a reopen, before its first frame.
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
  // After ENODEV (device unplugged), keep reopening it for this long, s (0..3600; 0 = end at
  // once, as before). Needs set_reopener(). A USB camera replugged takes ~1-2 s to reappear.
  double reopen_s = 10;
  // Pause between reopen attempts, ms (10..10000): shorter finds the device sooner, each
  // attempt opens and probes the device (a few ioctls).
  int reopen_interval_ms = 500;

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
  uint64_t reopens = 0;      // times the source vanished (ENODEV) and was opened again
  double reopen_lost_s = 0;  // wall time from each loss to the next frame after it, summed, s
};

class CaptureThread {
 public:
  CaptureThread(std::unique_ptr<FrameSource> source, LatestSlot<Frame>* slot,
                CaptureThreadOptions options = {});
  ~CaptureThread();  // stop()s and joins
  CaptureThread(const CaptureThread&) = delete;
  CaptureThread& operator=(const CaptureThread&) = delete;

  using Reopener = std::function<Status(std::unique_ptr<FrameSource>*)>;
  void set_frame_hook(std::function<void(const Frame&)> hook);  // before start()
  // Before start(): how to open the same device again after ENODEV (see the header comment).
  void set_reopener(Reopener reopener);
  // Before start(): runs on the capture thread after each successful reopen.
  void set_reopen_hook(std::function<void()> hook);
  // Starts the source and the thread.
  Status start();
  // Asks the thread to stop, joins it, stops the source, closes the slot. Idempotent.
  void stop();
  // True once the stream ended (kEnd), failed, or stop() was called.
  bool finished() const { return finished_.load(); }
  // kEnd when the stream ended normally, Ok while running or after stop(), else the error.
  Status status() const;
  CaptureStats stats() const;
  // The source's, as opened (a reopened device must match it).
  const SourceInfo& info() const { return info_; }

 private:
  void run();
  // After `why` (ENODEV): closes the source, opens it again until reopen_s runs out. Ok with a
  // started source_, Ok with none when stop() was asked meanwhile, else the error that ends it.
  Status reopen(const Status& why);
  void add_source_counts();  // folds the dying source's counters into base_
  std::unique_ptr<FrameSource> source_;
  SourceInfo info_;
  Reopener reopener_;
  std::function<void()> reopen_hook_;
  SourceStats base_;  // counters of the sources closed by reopens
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
