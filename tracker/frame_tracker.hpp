// tracker/frame_tracker.hpp — one frame after the other: the fit, loss of track, recovery.
//
//   tracker::FrameTracker trk(model, mesh, textures, rig, options);   // once
//   trk.set_initial_pose(pose);       // optional: else the pose of the neutral texture's frame
//   tracker::TrackResult r;
//   for (each decoded frame) { trk.track(bgr, &r); publish(r); }      // never freezes
//
// Each frame starts from the previous estimate (the paper's scheme; frame 1 from neutral). A
// frame is *bad* when its RMS exceeds `lost_rms`, a parameter leaves ±`max_abs_param`, a view's
// gain leaves [0.5, 2] (a black or blown-out frame is "explained" by a gain of 0), or too few
// samples are visible. `lost_after` bad frames in a row declare the track lost: from then on
// every frame is re-initialised — parameters neutral, head pose from the Haar face detection
// (FaceLocator) and from the last good pose, a few yaw/pitch candidates about each scored on
// the coarsest level — and fitted from the best candidate, then (while the fit is bad) from the
// two best of each base in turn; the first good frame after a loss is `recovered`.
//
// The detector's anchor (where its box centre lies in the head frame, box width × depth) is
// learned on the first good frame and re-learned every 251 good frames. That costs a Haar
// detection on the whole frame (85–110 ms): on the first good frame it is the re-initialisation's
// own detection of the same frame, reused; the re-learning runs on a worker thread (started by
// the constructor, at the creating thread's scheduling policy: normally not the tracker's
// SCHED_FIFO) from a copy of the frame, and its result is applied kAnchorPickupFrames frames
// later — waiting for the worker if it is not done — or before a re-initialisation, whichever
// comes first. The anchor is only used by re-initialisations, so the results are those of a
// detection inside the frame's fit, on any frame sequence, paced or not (the pickup frame is
// fixed: replays stay deterministic). One difference: when no face is found while the anchor
// is still unknown, the next try is on the first good frame after the result is applied, not
// on the very next good frame.
//
// Pitfalls: the fit state is never smoothed (smoothing would bias the next frame's start);
// only the published result is, with options.smooth. Not thread-safe: one per thread (the
// worker is private; its FaceLocator is handed over, never shared at the same time).
#pragma once

#include <Eigen/Geometry>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "base/clock.hpp"
#include "tracker/face_locator.hpp"
#include "tracker/fitter.hpp"
#include "tracker/result.hpp"

namespace mother::tracker {

// The pose of a texture's training frame: its vertices (head frame) against their pixels in
// both views, triangulated through the rig and aligned (Umeyama, no scale). False when fewer
// than 6 vertices are seen in both views.
bool texture_pose(const render::Texture& t, const calib::Rig& rig, Eigen::Isometry3d* pose);

using base::thread_cpu_us;  // TrackResult's CPU timings (base/clock.hpp)

class FrameTracker {
 public:
  FrameTracker(const model::FaceModel& model, const render::FaceMesh& mesh,
               const render::TextureSet& textures, const calib::Rig& rig,
               const TrackOptions& options);
  ~FrameTracker();  // stops the anchor worker (a detection under way is finished, dropped)
  FrameTracker(const FrameTracker&) = delete;
  FrameTracker& operator=(const FrameTracker&) = delete;

  // Frames between handing a re-learning detection to the worker and applying its result
  // (0.5 s at 60 fps; the detection takes ~0.1 s of one core).
  static constexpr int kAnchorPickupFrames = 30;

  void set_initial_pose(const Eigen::Isometry3d& camera_from_head);
  // Or a whole state (parameters, pose, illumination), e.g. a previous session's last fit: the
  // next frame starts from it as from a tracked frame's estimate.
  void set_initial_state(const FitState& s);
  // Fits `bgr` (the full rig frame, CV_8UC3) and fills everything in *r but frame, sequence,
  // timestamp, latency and decode time.
  void track(const cv::Mat& bgr, TrackResult* r);
  // Forget the track: the next frame is re-initialised as after a loss.
  void reset();

  FrameFitter& fitter() { return fitter_; }
  const FitState& state() const { return state_; }
  bool lost() const { return lost_; }
  // The learned anchor (tests): known, the face centre in the head frame, box width × depth.
  bool anchor_known() const { return anchor_known_; }
  const Eigen::Vector3d& anchor_in_head() const { return anchor_in_head_; }
  double width_times_depth() const { return width_times_depth_; }
  // Anchor detections run so far: inline (in track(), on the tracker's thread), reused (the
  // re-initialisation's of the same frame) and on the worker.
  struct AnchorCounts {
    int inline_runs = 0, reused = 0, worker_runs = 0;
  };
  const AnchorCounts& anchor_counts() const { return anchor_counts_; }
  // Off: every anchor detection runs inline, as before the worker (tests compare the two).
  void set_anchor_worker(bool on) { use_worker_ = on; }

 private:
  void reinitialise(const cv::Mat& bgr);
  // The re-initialisation's candidate poses: the two best of each base (the detection, the last
  // good pose), best coarse cost first; the fit starts from several while it is bad.
  std::vector<FitState> starts_;
  bool is_bad(const FitStats& st) const;
  // The anchor from a detection on a frame fitted to camera_from_head.
  void learn_anchor(const FaceLocator::Detection& d, const Eigen::Isometry3d& camera_from_head);
  // Hands bgr (copied into a buffer allocated on the first frame) to the worker.
  void start_anchor_job(const cv::Mat& bgr);
  // Waits for the worker's detection and learns from it (nothing when none is pending).
  void finish_anchor_job();
  void anchor_worker();

  const model::FaceModel& model_;
  const calib::Rig& rig_;
  TrackOptions options_;
  FrameFitter fitter_;
  FaceLocator locator_;
  FitState state_, last_good_;
  bool lost_ = true;  // the first frame is initialised like a recovery
  bool first_ = true;
  int bad_run_ = 0;
  double last_rms_ = 0;  // the previous frame's RMS (seed's restart test), 0: none
  // Learned from good frames: the detector's face centre in the head frame, box width × depth.
  bool anchor_known_ = false;
  Eigen::Vector3d anchor_in_head_ = Eigen::Vector3d::Zero();
  double width_times_depth_ = 0;
  int frames_since_anchor_ = 0;
  AnchorCounts anchor_counts_;
  bool use_worker_ = true;
  // The re-initialisation's detection of the current frame (reused by the anchor's learning).
  bool have_reinit_detection_ = false;
  FaceLocator::Detection reinit_detection_;
  // The worker. Tracker side: job_pending_ (handed over, not applied yet), job_age_ (frames
  // since). Under mu_: job_todo_ (the worker's turn), job_done_, stop_; while the worker owns
  // the job it alone touches job_bgr_, locator_ and job_result_.
  bool job_pending_ = false;
  int job_age_ = 0;
  Eigen::Isometry3d job_pose_ = Eigen::Isometry3d::Identity();
  double job_width_times_depth_ = 0;
  cv::Mat job_bgr_;
  FaceLocator::Detection job_result_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool job_todo_ = false, job_done_ = false, stop_ = false;
  std::thread worker_;  // started by the constructor's body, joined by the destructor
  // Smoothed output.
  bool have_smooth_ = false;
  model::Params smooth_params_ = model::Params::Zero();
  Eigen::Isometry3d smooth_pose_ = Eigen::Isometry3d::Identity();
};

}  // namespace mother::tracker
