// calib/rig.hpp — the calibrated mirror rig: one camera (K, OpenCV distortion) and a planar
// mirror n·x = d, plus the split of each frame into a direct and a mirror view.
//
//   calib::Rig rig;
//   base::Status s = calib::Rig::load("rig.yaml", &rig);      // written by `mother calibrate`
//   calib::Rig::Projection p = rig.project(x_in_camera);          // full-frame pixels, both views
//   if (p.direct_valid && p.mirror_valid) {
//     calib::Rig::Triangulation t = rig.triangulate(p.direct, p.mirror);
//     // t.x_in_camera ≈ x_in_camera, t.residual_px ≈ 0
//   }
//
// Geometry (camera frame, OpenCV axes: x right, y down, z forward; mm): the mirror is the plane
// n·x = d with unit n pointing from the camera toward the mirror and d > 0. A point x is seen in
// the mirror exactly where the camera would see its reflection x' = (I − 2nnᵀ)x + 2dn, with the
// same K and distortion, in full-frame pixels: the mirror view is a virtual camera posed as the
// reflection of the real one (det −1), so the direct↔mirror "stereo" has 3 degrees of freedom.
//
// Pitfalls: mirror pixels are full-frame pixels of the *unflipped* frame (ViewMap::to_full undoes
// the flip used for detection). Validity only means "in front of the camera (and of the mirror)
// and inside the view's split rectangle"; the finite mirror frame may still hide a point.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "capture/split.hpp"
#include "base/status.hpp"

namespace mother::calib {

// Plausible focal lengths, per pixel of image width: a fisheye (≈ 0.3) up to a long telephoto.
inline constexpr double kMinFocalPerWidth = 0.05, kMaxFocalPerWidth = 100;
inline constexpr double kMaxDistortion = 1000;  // |k1..k3|, |p1|, |p2| of a sane lens

struct Rig {
  cv::Size image_size{640, 480};                                // frame size, pixels
  cv::Matx33d K = cv::Matx33d::eye();                           // intrinsics, pixels
  cv::Vec<double, 5> dist{0, 0, 0, 0, 0};                       // k1 k2 p1 p2 k3 (OpenCV order)
  capture::SplitGeometry split;                                 // where each view is in the frame
  Eigen::Vector3d mirror_normal{1, 0, 0};                       // unit, camera → mirror
  double mirror_distance_mm = 1;                                // d > 0
  double rms_direct_px = 0, rms_mirror_px = 0, rms_all_px = 0;  // calibration residuals
  int frames_used = 0;                                          // frames the calibration used
  bool intrinsics_only = false;  // from a grid session (calibrate --intrinsics-only): K and dist
                                 // only, the mirror is not calibrated (use it as --intrinsics)
  std::string date;              // ISO 8601 UTC, when calibrated

  struct Projection {
    cv::Point2d direct, mirror;  // full-frame pixels
    bool direct_valid = false;   // in front of the camera and inside split.direct
    bool mirror_valid = false;   // x on the camera side of the mirror, x' in front, in split.mirror
  };
  struct Triangulation {
    Eigen::Vector3d x_in_camera = Eigen::Vector3d::Zero();  // mm
    double residual_px = 0;  // RMS reprojection error over the 4 coordinates
    bool ok = false;         // false when the rays are (nearly) parallel or behind the camera
  };

  Projection project(const Eigen::Vector3d& x_in_camera) const;
  // DLT on undistorted points (P = K[I|0], P' = K[I|0]·D), then Gauss–Newton on pixel error.
  Triangulation triangulate(cv::Point2d direct_px, cv::Point2d mirror_px) const;

  Eigen::Vector3d reflect(const Eigen::Vector3d& x) const;
  Eigen::Matrix4d reflection() const;  // D, 4×4, its own inverse
  // Distorted full-frame pixel → ideal normalised coordinates (x/z, y/z).
  cv::Point2d undistort(cv::Point2d px) const;

  // Finite numbers; focal lengths in kMin/kMaxFocalPerWidth × width, principal point inside the
  // image, K's last row [0 0 1], |dist| ≤ kMaxDistortion, a unit mirror normal and d > 0 (unless
  // intrinsics_only), split rectangles inside the image. `why` names the rig.yaml key.
  bool check(std::string* why) const;
  // OpenCV FileStorage YAML. load() checks the contents and names the file in errors; it refuses
  // an intrinsics-only file (no mirror) unless allow_intrinsics_only.
  base::Status save(const std::string& path) const;
  static base::Status load(const std::string& path, Rig* rig,
                              bool allow_intrinsics_only = false);
};

}  // namespace mother::calib
