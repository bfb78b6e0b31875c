// tracker/tracker_thread.hpp — the tracker on its own thread: newest frame in, result out.
//
//   capture::LatestSlot<capture::Frame> slot;                 // live: camera never waits
//   capture::CaptureThread cap(std::move(source), &slot);
//   tracker::TrackerThread trk(&frame_tracker);
//   trk.set_consumer([&](const tracker::TrackResult& r, const cv::Mat& bgr) { csv.write(r); });
//   cap.start();
//   trk.start_live(&slot, CLOCK_MONOTONIC);   // or start_replay(source.get()): every frame
//   trk.join();                                // returns when the slot closes / source ends
//   tracker::TrackerThreadStats st = trk.stats();
//
// Live: takes the newest frame from the capture thread's latest-wins slot (so at most one frame
// is in flight and the capture thread never waits), decodes it, fits it, publishes the result
// to the consumer on this thread. Frames skipped between two fitted ones (sequence gaps: the
// slot's overwrites and the driver's drops) are counted as dropped. Replay: pulls every frame
// from the source itself (recordings fitted as fast as the fit goes, none dropped).
// Latency: host clock at publication − driver timestamp, when the source's clock is a host
// clock (pass its clockid; −1 for replays, whose timestamps are the recorded ones).
//
// Pitfalls: exceptions never cross the thread — a fit that throws ends the thread with an error
// in status(). The consumer runs on the tracker thread: keep it short (it delays the next fit).
// The cv::Mat given to the consumer is reused for the next frame: clone it to keep it.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "capture/frame.hpp"
#include "capture/latest_slot.hpp"
#include "capture/source.hpp"
#include "base/status.hpp"
#include "tracker/frame_tracker.hpp"

namespace mother::tracker {

struct TrackerThreadStats {
  uint64_t fitted = 0;         // frames fitted and published
  uint64_t dropped = 0;        // frames never fitted (sequence gaps between fitted frames)
  uint64_t decode_failed = 0;  // frames that did not decode (corrupt, wrong size)
  uint64_t lost_frames = 0;    // results with status lost
  double fit_us_total = 0, decode_us_total = 0;
};

class TrackerThread {
 public:
  using Consumer = std::function<void(const TrackResult&, const cv::Mat& bgr)>;

  explicit TrackerThread(FrameTracker* tracker);
  ~TrackerThread();  // stop() + join()
  TrackerThread(const TrackerThread&) = delete;
  TrackerThread& operator=(const TrackerThread&) = delete;

  void set_consumer(Consumer c);  // before start
  // Before start: called on the tracker thread when it ends, whatever the reason (end of the
  // source, max_frames, stop(), an error) — e.g. to close a render::AvatarFeed.
  void set_on_exit(std::function<void()> f);
  // Before start: per camera sequence, the RMS at which the seed method stops (FrameFitter::
  // set_seed_target): seed's time to reach another run's error on the same frames.
  void set_seed_targets(std::map<uint64_t, double> rms_by_sequence);
  // max_frames > 0: stop after that many fitted frames.
  void start_live(capture::LatestSlot<capture::Frame>* slot, int latency_clock,
                  uint64_t max_frames = 0);
  void start_replay(capture::FrameSource* source, uint64_t max_frames = 0);
  void stop();  // asks the thread to end after the current frame
  void join();
  // Ok, kEnd after a replay's end, or the error that ended the thread.
  base::Status status() const;
  TrackerThreadStats stats() const;

 private:
  void handle(const capture::Frame& f, int latency_clock);
  void run_live(capture::LatestSlot<capture::Frame>* slot, int clock, uint64_t max_frames);
  void run_replay(capture::FrameSource* source, uint64_t max_frames);

  FrameTracker* tracker_;
  Consumer consumer_;
  std::function<void()> on_exit_;
  std::thread thread_;
  std::map<uint64_t, double> seed_targets_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  base::Status status_;
  TrackerThreadStats stats_;
  // Thread-local state (only touched by the tracker thread).
  cv::Mat bgr_;
  TrackResult result_;
  bool have_last_ = false;
  uint64_t last_sequence_ = 0;
};

}  // namespace mother::tracker
