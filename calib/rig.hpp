// calib/rig.hpp — the calibrated mirror rig: one camera (K, OpenCV distortion) and a planar
// mirror n·x = d, plus the split of each frame into a direct and a mirror view — or a monocular
// rig (an ordinary webcam, no mirror): the whole frame is one direct view.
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
// Monocular (`monocular`, has_mirror() false): no plane, split.direct the whole frame,
// split.mirror the empty rectangle {0, 0, 0, 0}; project() never gives a mirror pixel
// (mirror_valid false) and triangulate() returns ok = false. Make one from the intrinsics
// (Rig::make_monocular) or from a two-view rig of the same camera (without_mirror: K and dist
// kept). Its rig.yaml says `mirror: none` and has no split_mirror / mirror_normal /
// mirror_distance_mm keys (a file with `mirror: none` and any of them is refused):
//
//   calib::Rig mono = calib::Rig::make_monocular({640, 480}, K, dist);
//   mono.save("webcam.yaml");              // image_width … dist, split_direct, mirror: none, …
//
// Pitfalls: mirror pixels are full-frame pixels of the *unflipped* frame (ViewMap::to_full undoes
// the flip used for detection). Validity only means "in front of the camera (and of the mirror)
// and inside the view's split rectangle"; the finite mirror frame may still hide a point.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "base/status.hpp"
#include "capture/split.hpp"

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
  bool monocular = false;        // no mirror: one direct view (split.direct), no plane; the
                                 // mirror_* fields and split.mirror are unused ({0, 0, 0, 0})
  std::string date;              // ISO 8601 UTC, when calibrated

  bool has_mirror() const { return !monocular; }
  // A monocular rig of a camera with intrinsics K and distortion `dist` at `image_size`.
  static Rig make_monocular(cv::Size image_size, const cv::Matx33d& K,
                            const cv::Vec<double, 5>& dist);
  // This camera without its mirror (the mirror taken away, the camera left where it is): K,
  // dist, image size, date, frames_used and rms_direct_px kept; split.direct = the whole frame.
  // Also from an intrinsics-only rig (a grid session): that is all a monocular rig needs.
  Rig without_mirror() const;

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
  // A monocular rig has no second view: ok = false.
  Triangulation triangulate(cv::Point2d direct_px, cv::Point2d mirror_px) const;

  Eigen::Vector3d reflect(const Eigen::Vector3d& x) const;
  Eigen::Matrix4d reflection() const;  // D, 4×4, its own inverse
  // Distorted full-frame pixel → ideal normalised coordinates (x/z, y/z).
  cv::Point2d undistort(cv::Point2d px) const;

  // Finite numbers; focal lengths in kMin/kMaxFocalPerWidth × width, principal point inside the
  // image, K's last row [0 0 1], |dist| ≤ kMaxDistortion, a unit mirror normal and d > 0 (unless
  // intrinsics_only or monocular), split rectangles inside the image (monocular: split.mirror
  // exactly {0, 0, 0, 0}, not intrinsics_only). `why` names the rig.yaml key.
  bool check(std::string* why) const;
  // OpenCV FileStorage YAML. load() checks the contents and names the file in errors; it refuses
  // an intrinsics-only file (no mirror) unless allow_intrinsics_only, and a monocular one
  // (`mirror: none`) unless allow_monocular: the steps that need the mirror's second view
  // (calibrate, measure, build-model, textures) keep refusing it with a message that says so.
  // A two-view rig's file has the same keys and bytes as before monocular rigs existed.
  base::Status save(const std::string& path) const;
  static base::Status load(const std::string& path, Rig* rig, bool allow_intrinsics_only = false,
                           bool allow_monocular = false);
};

}  // namespace mother::calib
