// calib/calibrate.hpp — mirror-rig calibration from AprilTag detections on the bite-plane target.
//
//   std::vector<calib::FrameTags> frames = ...;      // detections per frame (frames.hpp)
//   calib::CalibOptions opt;                         // defaults suit the rendered fixture
//   calib::CalibResult res;
//   base::Status s = calib::calibrate(frames, layout, {640, 480},
//                                        capture::SplitGeometry::halves(640, 480), opt, &res);
//   if (!s.ok()) { std::cerr << s.message; return s.exit_code(); }   // kBadInput → exit 2
//   res.rig.save("rig.yaml");
//
// Model: one camera (fx fy cx cy, k1 k2 p1 p2 k3) and a mirror plane n·x = d (3 DOF, n on the
// unit sphere); frame i's target pose camera_from_target_i (6 DOF). A target corner X is seen
// directly at π(R_i X + t_i) and in the mirror at π(reflect(R_i X + t_i)), π with the same
// intrinsics. Start: intrinsics from homographies of coplanar tag groups in the direct view
// (cv::calibrateCamera), poses by PnP, the mirror from the direct pose vs the pose PnP finds for
// the reflected target (reflection = R_m S Rᵀ, d = n·(t + t_m)/2). Then one joint robust (Huber)
// Ceres refinement over all corners of both views, frames with large residuals rejected, repeat.
//
// Tags clipped by a view's edge or flagged partly hidden by the detector (TagDetection::occluded:
// a handful of such sightings move a session's principal point by tenths of a px) are ignored,
// tags seen more obliquely than max_incidence_deg (at the start poses) are left out, small tags'
// corners weigh less (full_weight_side_px), and after each solve single outlier tags (half
// hidden) are dropped before whole frames are judged; a narrow session (low coverage) is warned
// about (result.warnings). Why: a few biased corners move the intrinsics more than many good
// ones steady them. The measurements behind the options: docs/notes/calib.md.
//
// Inputs: detections in full-frame pixels (centres at integers), the target layout in mm, the
// image size and split. Output: CalibResult (the Rig: K in px, distortion, mirror plane n·x = d in
// the camera frame, mm; per-frame poses camera_from_target; residuals in px). calibrate() owns
// nothing after it returns and keeps no state; it runs Ceres on `threads` threads of its own,
// calls `progress` on the calling thread, and may be called from any thread (one per result).
//
// Pitfalls: k3 is weakly observable over a small field and trades against k1/k2 (and focal): it
// stays fixed at 0 unless estimate_k3; p1, p2 are estimated (estimate_tangential) since fixing
// them at 0 moves the principal point instead, but over a narrow session they trade against it.
// Frames at a single pose make intrinsics unobservable: refused (kBadInput) unless intrinsics are
// fixed.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "calib/detect.hpp"
#include "calib/layout.hpp"
#include "calib/rig.hpp"

namespace mother::calib {

// Detections of one frame.
struct FrameTags {
  int index = 0;                   // frame index over all input recordings, in order
  std::string source;              // recording it came from
  int frame_in_source = 0;         // index inside that recording
  std::vector<TagDetection> tags;  // both views, full-frame pixels
};

struct CalibOptions {
  int min_tags_direct = 2;        // frames with fewer known tags in the direct view are rejected
  int min_tags_mirror = 1;        // ... and in the mirror view; 0 keeps frames seen only
                                  // directly (their poses still constrain K and dist: a grid
                                  // session held in front of the face, for --intrinsics)
  double blur_ratio = 0.3;        // reject frames whose tag sharpness < ratio × median (0 = off)
  double huber_px = 1.0;          // robust loss scale, px: corners beyond it count linearly
  double max_frame_rms_px = 1.0;  // reject frames with RMS above max(this, outlier_factor×median)
  double outlier_factor = 4.0;    // ... relative to the median frame RMS
  double border_px = 3;           // drop tags with a corner closer than this to their view's
                                  // edge: clipped tags are found with corners off by 0.5–2 px
  double max_tag_rms_px = 0.25;   // after each solve, drop single tags whose corner RMS is
                                  // above max(this, tag_outlier_factor × median tag RMS):
                                  // grazing or partly hidden tags (1–2 px off) bias the
                                  // intrinsics (lower drops more; higher keeps the bias)
  double tag_outlier_factor = 3.0;   // ... relative to the median tag RMS (> 1)
  double max_incidence_deg = 55;     // 30..90: drop sightings whose tag is seen more obliquely
                                     // (angle between its normal and the line of sight, from
                                     // the start poses; 90 = keep all). Foreshortened 4:1 and
                                     // worse, a tag's edges are a few px long across and its
                                     // corners 2–5x less precise, yet weigh as much
  double full_weight_side_px = 48;   // 0 (off) or 4..200: tags whose shortest side in the image
                                     // is shorter weigh less, ∝ side² (detail::tag_weight):
                                     // small and foreshortened tags' corners are 2–5x noisier
  bool estimate_k3 = false;          // k3 free (wide lenses) or fixed at its start value (0)
  bool estimate_tangential = true;   // p1, p2 free (decentering). A real lens (and the
                                     // simulator's) has p ≈ 1e-3; fixed at 0 they are absorbed by
                                     // the principal point (px off). Over a narrow session they
                                     // trade against it instead: fix them (false) there
  bool fit_edge_bias = true;         // fit an edge bias per view and kind of corner fit (px,
                                     // CalibResult::edge_bias_px): the camera's response (ISP
                                     // sharpening, white clipping, a gamma other than sRGB)
                                     // under a blur makes tag squares look a fraction of a px
                                     // small or big, which the layout's tag sides vs spacing
                                     // expose (the detector fits a per-tag δ first:
                                     // GridRefineOptions::fit_edge_bias). Off, a webcam's
                                     // 0.05–0.09 px shrink tilted the mirror by 0.25°
  double blur_weight_px = 0.25;      // 0 (off) or 0.05..5: a sighting whose widest side's step
                                     // is wider than the view's sharpest (10th percentile) by e
                                     // weighs 1 / (1 + (e / this)²): motion blur biases corners
  double min_edge_bias_px = 0.02;    // 0..0.2: when every fitted edge bias is smaller, they are
                                     // held at 0 and the rig solved again: estimating them costs
                                     // precision (the clean fixture's 0.004 px: principal point
                                     // 0.04 → 0.12 px off), which such a bias does not repay
  bool square_pixels = false;        // fy = fx (one focal length): fewer unknowns for small targets
  bool fix_principal_point = false;  // (cx, cy) at the image centre: when the target covers a
                                     // small part of the frame, the principal point trades
                                     // against the mirror and poses (by several px)
  double min_rotation_spread_deg = 4;  // degenerate below this spread of target orientations
  int max_iterations = 200;            // Ceres iterations per solve
  int threads = 1;                     // Ceres threads. 1: the same rig from the same frames
                                       // every run (with 2, the sums differ in the last bits)
  bool baseline = false;               // also run cv::stereoCalibrate as the baseline, for
                                       // comparison: about as long as the rest of calibrate()
  bool precision = true;               // estimate the 1σ precision (CalibResult::uncertainty)
  // A grid session (mother target --grid): K and dist only, no mirror unknowns (mirror-view tags
  // count as the reflected target seen directly); the rig file it writes serves as --intrinsics.
  // Not more precise than a bite-plane session: the principal point's x still trades against a
  // yaw of the rig (docs/notes/calib.md).
  bool intrinsics_only = false;

  bool check(std::string* why) const;
};

// 1σ precision of the calibration (calibrate() fills it after the last solve): the scatter the
// same session would show with fresh corner noise, from the Gauss–Newton covariance scaled by the
// fit's own residual σ. Biases are not in it. The principal point is usually the weakest figure
// (it trades against a rotation of the whole rig): a large principal_point_px() is a cue to record
// a wider session or to pass --intrinsics from a grid session.
struct Uncertainty {
  bool ok = false;
  double sigma_px = 0;                // residual σ per coordinate (weighted), px
  double intr_std[4] = {0, 0, 0, 0};  // fx fy cx cy, px (0 when intrinsics are fixed)
  double dist_std[5] = {0, 0, 0, 0, 0};
  double mirror_normal_std_deg = 0;
  double mirror_distance_std_mm = 0;
  double principal_point_px() const { return std::hypot(intr_std[2], intr_std[3]); }
};

struct FrameResult {
  int index = 0;
  Eigen::Matrix4d camera_from_target = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d camera_from_head = Eigen::Matrix4d::Identity();
  double rms_direct_px = 0, rms_mirror_px = 0, rms_px = 0;
  int tags_direct = 0, tags_mirror = 0;
};

struct Rejection {
  int index = 0;
  std::string why;
};

// The two views as two free cameras (the mirror view flipped into an ordinary image): OpenCV's
// stereoCalibrate when tags are seen in both views, else its objective over all corners.
struct BaselineResult {
  bool ok = false;
  std::string why;     // when !ok
  std::string method;  // which of the two formulations ran (see baseline.hpp)
  double rms_px = 0;   // stereoCalibrate's RMS (both cameras)
  double rms_direct_px = 0, rms_mirror_px = 0;
  int frames = 0;      // frames with common tags
  cv::Matx33d K1, K2;  // K2 in flipped-view pixels
  cv::Vec<double, 5> dist1, dist2;
  cv::Matx33d R;  // x_view2 = R x_cam1 + T
  cv::Vec3d T;
  capture::PixelRect mirror_roi;            // for mapping full-frame mirror pixels to view 2
  Eigen::Vector3d implied_normal{1, 0, 0};  // mirror plane implied by (R, T), camera 1 frame
  double implied_distance_mm = 0;
  std::vector<int> frame_index;                     // per baseline frame: FrameTags::index
  std::vector<Eigen::Matrix4d> camera_from_target;  // per baseline frame (camera 1)

  // Camera 2 pixel from a full-frame mirror pixel.
  cv::Point2d to_view2(cv::Point2d full) const;
  // Triangulates with the baseline's two cameras (DLT on undistorted points).
  bool triangulate(cv::Point2d direct_px, cv::Point2d mirror_full_px, Eigen::Vector3d* x) const;
};

struct CalibResult {
  Rig rig;
  std::vector<FrameResult> frames;                  // used frames, in index order
  std::vector<Rejection> rejected;                  // with reasons
  double coverage_direct = 0, coverage_mirror = 0;  // fraction of a 10×10 grid per view
  int corners_direct = 0, corners_mirror = 0;       // corner observations used
  std::vector<cv::Point2d> corners_px[2];           // [direct, mirror] used corners, full frame
  std::vector<std::string> warnings;                // unknown ids, low coverage etc.
  int tags_at_border = 0;                           // tag sightings dropped near a view edge
  int tags_occluded = 0;                            // ... flagged partly hidden by the detector
  int tags_rejected = 0;                            // tag sightings dropped as outliers
  int tags_oblique = 0;                             // ... seen beyond max_incidence_deg
  Uncertainty uncertainty;                          // precision of rig (see Uncertainty)
  // Fitted edge bias (fit_edge_bias; > 0: squares seen bigger), px, [direct, mirror][corners
  // from the border fit, from the grid fit]; 0 where no such corners were used.
  double edge_bias_px[2][2] = {{0, 0}, {0, 0}};
  BaselineResult baseline;
  Rig start;  // the closed-form start (before refinement)
  // Wall time per stage (s), in order: "solve" (starts and refinement), "precision", "baseline"
  // (those that ran). `mother calibrate` puts its detection passes before them.
  std::vector<std::pair<std::string, double>> time_s;
};

using Progress = std::function<void(const std::string&)>;

// `intrinsics`: when non-null, K and dist are fixed to its values.
base::Status calibrate(const std::vector<FrameTags>& frames, const TargetLayout& layout,
                       cv::Size image_size, const capture::SplitGeometry& split,
                       const CalibOptions& options, CalibResult* result,
                       const Rig* intrinsics = nullptr, const Progress& progress = {});

// Helpers, exposed for tests and tools.
Eigen::Matrix4d pose_from_rvec_tvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec);
// Mirror plane from the direct pose and the pose PnP found for the reflected target (whose
// object points were mirrored by S = diag(1, −1, 1) in the target frame).
bool mirror_from_poses(const Eigen::Matrix4d& camera_from_target,
                       const Eigen::Matrix4d& camera_from_reflected, Eigen::Vector3d* n, double* d);

}  // namespace mother::calib
