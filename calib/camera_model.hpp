// calib/camera_model.hpp — OpenCV's pinhole + 5-coefficient distortion as one templated function,
// shared by the Rig (double), Ceres autodiff costs (Jet) and Gauss–Newton triangulation.
//
//   double intr[4] = {fx, fy, cx, cy}, dist[5] = {k1, k2, p1, p2, k3}, x[3] = {10, 0, 500}, uv[2];
//   calib::project_pinhole(intr, dist, x, uv);   // == cv::projectPoints with rvec = tvec = 0
//
// Model: xn = x/z, r² = |xn|², xd = xn (1 + k1 r² + k2 r⁴ + k3 r⁶) + [2 p1 xy + p2 (r² + 2x²),
// p1 (r² + 2y²) + 2 p2 xy]; u = fx xd + cx, v = fy yd + cy. Pitfalls: no check of z > 0 here
// (callers decide what "in front" means); the mirror view uses the same function on the reflected
// point, which is the whole point of a mirror rig (one camera, one set of intrinsics).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>

namespace mother::calib {

template <typename T>
inline void project_pinhole(const T* intr, const T* dist, const T* x, T* uv) {
  const T xn = x[0] / x[2], yn = x[1] / x[2];
  const T r2 = xn * xn + yn * yn;
  const T radial = T(1) + r2 * (dist[0] + r2 * (dist[1] + r2 * dist[4]));
  const T xd = xn * radial + T(2) * dist[2] * xn * yn + dist[3] * (r2 + T(2) * xn * xn);
  const T yd = yn * radial + dist[2] * (r2 + T(2) * yn * yn) + T(2) * dist[3] * xn * yn;
  uv[0] = intr[0] * xd + intr[2];
  uv[1] = intr[1] * yd + intr[3];
}

// Reflection through the plane n·x = d: x' = x − 2 (n·x − d) n  (= (I − 2nnᵀ)x + 2dn).
template <typename T>
inline void reflect_point(const T* n, const T& d, const T* x, T* out) {
  const T s = T(2) * (n[0] * x[0] + n[1] * x[1] + n[2] * x[2] - d);
  out[0] = x[0] - s * n[0];
  out[1] = x[1] - s * n[1];
  out[2] = x[2] - s * n[2];
}

}  // namespace mother::calib
