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
// Latency (latency()): glass to parameters, when the source's timestamps are on a host clock
// (pass its clockid to start_live: CLOCK_MONOTONIC for V4L2 and the paced fake device, which
// stamps its delivery time like a driver; CLOCK_BOOTTIME for libcamera; −1 for recordings,
// whose timestamps are the recorded ones and say nothing about arrival). Per published frame,
// on that clock: arrival → taken from the slot (wait), decode, fit, arrival → handed to the
// consumer (total, also TrackResult::latency_us), the consumer's own run (publish), arrival →
// mark_sent() (an output's send, e.g. VMC/OSC), and how long the thread was off the CPU while
// decoding and fitting (other processes on a shared machine). Fixed-size histograms: nothing
// is allocated per frame.
//
// Pitfalls: exceptions never cross the thread — a fit that throws ends the thread with an error
// in status(). The consumer runs on the tracker thread: keep it short (it delays the next fit).
// The cv::Mat given to the consumer is reused for the next frame: clone it to keep it.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "base/status.hpp"
#include "capture/frame.hpp"
#include "capture/latest_slot.hpp"
#include "capture/source.hpp"
#include "tracker/frame_tracker.hpp"
#include "tracker/latency.hpp"

namespace mother::tracker {

struct TrackerThreadStats {
  uint64_t fitted = 0;   // frames fitted and published
  uint64_t dropped = 0;  // frames never fitted (sequence gaps between fitted frames)
  // Of those, the gaps after a steady frame (one tracked from its predecessor's estimate): not
  // the frames missed while the first frame or a re-initialisation searched for the face.
  uint64_t dropped_tracking = 0;
  uint64_t decode_failed = 0;  // frames that did not decode (corrupt, wrong size)
  uint64_t lost_frames = 0;    // results with status lost
  uint64_t resets = 0;         // request_reset()s carried out (each before the next frame)
  double fit_us_total = 0, decode_us_total = 0;
};

// The per-frame latencies of a run, µs (see the header's comment). Arrival-based ones (total,
// total_tracking, wait, sent) only when `valid` (a host clock); the stages always. The stages
// are taken on CLOCK_MONOTONIC back to back: wait + decode + fit = total.
struct TrackerLatency {
  bool valid = false;               // start_live got a clock: arrival times are meaningful
  LatencyHistogram total;           // arrival → the result handed to the consumer (published)
  LatencyHistogram total_tracking;  // the same, on frames after a steady one (stats())
  LatencyHistogram beyond_fit_tracking;  // on those frames, total − fit: wait + decode + hand-off
  LatencyHistogram wait;                 // arrival → taken from the slot (driver, capture, slot)
  LatencyHistogram decode;               // taken → decoded
  LatencyHistogram fit;                  // decoded → fitted (FrameTracker::track, wall clock)
  LatencyHistogram off_cpu;              // of decode + fit, the time this thread was off the CPU
  LatencyHistogram publish;              // the consumer's run (the outputs: files, OSC, view feed)
  LatencyHistogram sent;                 // arrival → mark_sent()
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
  // Before start: per camera sequence, the timestamp to publish in TrackResult::timestamp_us
  // instead of the frame's own (a paced fake device stamps its delivery time, like a driver;
  // this keeps the recording's clock in the outputs). Latency always uses the frame's own.
  void set_published_timestamps(std::map<uint64_t, int64_t> timestamp_us_by_sequence);
  // max_frames > 0: stop after that many fitted frames.
  void start_live(capture::LatestSlot<capture::Frame>* slot, int latency_clock,
                  uint64_t max_frames = 0);
  void start_replay(capture::FrameSource* source, uint64_t max_frames = 0);
  void stop();  // asks the thread to end after the current frame
  void join();
  // Ok, kEnd after a replay's end, or the error that ended the thread.
  base::Status status() const;
  TrackerThreadStats stats() const;
  // A copy of the latency histograms (~120 KB: call it after join(), not per frame).
  TrackerLatency latency() const;
  // From the consumer only (on the tracker thread): records now − the current frame's arrival
  // in latency().sent, e.g. right after the VMC/OSC send. Does nothing without a clock.
  void mark_sent();
  // Any thread: the next frame is re-initialised as after a loss (FrameTracker::reset: from the
  // face detection and the last good pose, not from the previous estimate) and the sequence
  // gaps are counted afresh from it. For the capture thread's reopen hook: a replugged camera's
  // sequence restarts, and the head has moved while it was away.
  void request_reset();

 private:
  void handle(const capture::Frame& f, int latency_clock);
  void run_live(capture::LatestSlot<capture::Frame>* slot, int clock, uint64_t max_frames);
  void run_replay(capture::FrameSource* source, uint64_t max_frames);

  FrameTracker* tracker_;
  Consumer consumer_;
  std::function<void()> on_exit_;
  std::thread thread_;
  std::map<uint64_t, double> seed_targets_;
  std::map<uint64_t, int64_t> published_ts_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> reset_requested_{false};
  mutable std::mutex mu_;
  base::Status status_;
  TrackerThreadStats stats_;
  std::unique_ptr<TrackerLatency> latency_ = std::make_unique<TrackerLatency>();  // under mu_
  // Thread-local state (only touched by the tracker thread).
  cv::Mat bgr_;
  TrackResult result_;
  bool have_last_ = false;
  uint64_t last_sequence_ = 0;
  int clock_ = -1;            // the arrival clock of this run (start_live's), −1: none
  int64_t arrival_us_ = 0;    // the current frame's arrival on clock_ (for mark_sent)
  bool last_steady_ = false;  // the previous fitted frame was steady (see TrackerThreadStats)
  bool last_lost_ = false;    // the previous fitted frame was lost
};

}  // namespace mother::tracker
