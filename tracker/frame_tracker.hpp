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
// (FaceLocator) or else the last good pose, the best of a few yaw/pitch candidates scored on
// the coarsest level — and fitted; the first good frame after a loss is `recovered`.
//
// Pitfalls: the fit state is never smoothed (smoothing would bias the next frame's start);
// only the published result is, with options.smooth. Not thread-safe: one per thread.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>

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

 private:
  void reinitialise(const cv::Mat& bgr);
  // The re-initialisation's candidate poses, best coarse cost first (seed starts from several).
  std::vector<FitState> starts_;
  bool is_bad(const FitStats& st) const;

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
  // Smoothed output.
  bool have_smooth_ = false;
  model::Params smooth_params_ = model::Params::Zero();
  Eigen::Isometry3d smooth_pose_ = Eigen::Isometry3d::Identity();
};

}  // namespace mother::tracker
