// sim/camera.hpp — the virtual camera: a pinhole with OpenCV's distortion model.
//
// Camera frame = OpenCV convention: x right, y down, z forward (mm). Pixel coordinates are
// OpenCV's: integer values are pixel centres, (0, 0) is the centre of the top-left pixel.
//
//   sim::CameraModel cam;                          // 640x480, fx = fy = 650, small distortion
//   Eigen::Vector2d px;
//   if (cam.project(Eigen::Vector3d(10, 20, 500), &px)) ...;   // same as cv::projectPoints
//   Eigen::Vector2d xn = cam.undistort(px);        // back to ideal normalised coordinates
//
// Distortion (k1, k2, p1, p2, k3) is exactly OpenCV's: with r² = x² + y² of the normalised
// point, x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2 x²), y_d likewise; then
// u = fx x_d + cx, v = fy y_d + cy. Pitfalls: undistort() is iterative (Newton) and only valid
// inside the region where the distortion is monotonic — keep coefficients "small" (check()
// verifies monotonicity over the image diagonal).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace mother::sim {

struct CameraModel {
  int width = 640;    // image width, pixels (16..4096)
  int height = 480;   // image height, pixels (16..4096)
  double fx = 650;    // focal length, pixels; 650 at 640 px ≈ 52° horizontal field of view
  double fy = 650;    // focal length, pixels (square pixels: fy = fx)
  double cx = 321.3;  // principal point, pixels (near the centre, never exactly on it)
  double cy = 238.2;
  double k1 = -0.06;  // radial distortion (barrel < 0); |k| ≲ 0.3
  double k2 = 0.04;
  double p1 = 0.0008;  // tangential distortion (decentring); |p| ≲ 0.01
  double p2 = -0.0005;
  double k3 = 0.0;

  bool check(std::string* why) const;

  Eigen::Matrix3d K() const;
  std::array<double, 5> dist() const { return {k1, k2, p1, p2, k3}; }
  // Normalised ideal (x/z, y/z) → normalised distorted.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  // Distorted pixel → ideal normalised coordinates (Newton iterations, ~1e-12 precision).
  Eigen::Vector2d undistort(const Eigen::Vector2d& px) const;
  // Point in camera coordinates (mm) → distorted pixel. False (px untouched) when z ≤ 1e-6.
  bool project(const Eigen::Vector3d& x_in_camera, Eigen::Vector2d* px) const;
  // Scales the intrinsics for another image size (same field of view).
  CameraModel resized(int new_width, int new_height) const;
};

}  // namespace mother::sim
