// render/raster.hpp — the small geometric kernels shared by texture capture and the CPU
// synthesis: the rig's projection with its Jacobian, and a triangle scan converter.
//
//   render::ViewCamera cam = render::ViewCamera::of(rig, render::kMirror, camera_from_head);
//   Eigen::Vector3f xv = cam.to_view(x_in_head);        // virtual camera frame (mirror: reflected)
//   Eigen::Vector2f px;  Eigen::Matrix<float, 2, 3> J;
//   cam.project(xv, &px, &J);                           // J = d(px)/d(xv)
//   render::raster_triangle(p0, p1, p2, clip, [&](int x, int y, float l0, float l1, float l2)
//   {...});
//
// The projection is calib::project_pinhole (OpenCV's 5-coefficient model) on the point in the
// view's camera: for the mirror view that is the reflection of the camera-frame point, so
// to_view() is the reflection ∘ camera_from_head and the chain rule for d(px)/d(x_in_head) is
// J · view_from_head.linear(). Triangles are scan-converted in pixel space between their
// distorted vertex projections (triangles are a few pixels wide: the distortion is locally
// affine); callbacks get the pixel (integer centre) and its screen-space barycentrics.
//
// Pitfalls: project() does not check z > 0 (callers do). The rasteriser visits pixels whose
// centre is inside or on an edge, clipped to `clip` (inclusive-exclusive integer bounds).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "calib/rig.hpp"

namespace mother::render {

struct ClipRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixels [x0, x1) × [y0, y1)
};

struct ViewCamera {
  Eigen::Matrix3f R;               // view_from_head rotation part (det −1 for the mirror view)
  Eigen::Vector3f t;               // view_from_head translation, mm
  Eigen::Vector3f centre_in_head;  // the (virtual) camera centre in the head frame
  float fx = 1, fy = 1, cx = 0, cy = 0;
  float dist[5] = {0, 0, 0, 0, 0};
  bool mirror = false;
  ClipRect clip;  // the view's split rectangle

  static ViewCamera of(const calib::Rig& rig, int view, const Eigen::Isometry3d& camera_from_head) {
    ViewCamera c;
    Eigen::Matrix4d m = camera_from_head.matrix();
    if (view == 1) m = rig.reflection() * m;
    c.R = m.topLeftCorner<3, 3>().cast<float>();
    c.t = m.topRightCorner<3, 1>().cast<float>();
    c.centre_in_head =
        (-(m.topLeftCorner<3, 3>().inverse() * m.topRightCorner<3, 1>())).cast<float>();
    c.fx = float(rig.K(0, 0)), c.fy = float(rig.K(1, 1));
    c.cx = float(rig.K(0, 2)), c.cy = float(rig.K(1, 2));
    for (int i = 0; i < 5; ++i) c.dist[i] = float(rig.dist[i]);
    c.mirror = view == 1;
    const capture::PixelRect& r = view == 1 ? rig.split.mirror : rig.split.direct;
    c.clip = {r.x, r.y, r.x + r.w, r.y + r.h};
    return c;
  }
  Eigen::Vector3f to_view(const Eigen::Vector3f& x_in_head) const { return R * x_in_head + t; }

  // Pixel of a view-frame point (z > 0), and optionally d(px)/d(xv).
  void project(const Eigen::Vector3f& xv, Eigen::Vector2f* px,
               Eigen::Matrix<float, 2, 3>* J = nullptr) const {
    const float iz = 1.f / xv.z(), xn = xv.x() * iz, yn = xv.y() * iz;
    const float k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
    const float r2 = xn * xn + yn * yn;
    const float rad = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const float xd = xn * rad + 2 * p1 * xn * yn + p2 * (r2 + 2 * xn * xn);
    const float yd = yn * rad + p1 * (r2 + 2 * yn * yn) + 2 * p2 * xn * yn;
    *px = Eigen::Vector2f(fx * xd + cx, fy * yd + cy);
    if (!J) return;
    const float drad = k1 + r2 * (2 * k2 + 3 * k3 * r2);                   // d(rad)/d(r²)
    const float a = rad + 2 * xn * xn * drad + 2 * p1 * yn + 6 * p2 * xn;  // dxd/dxn
    const float b = 2 * xn * yn * drad + 2 * p1 * xn + 2 * p2 * yn;        // dxd/dyn = dyd/dxn
    const float d = rad + 2 * yn * yn * drad + 6 * p1 * yn + 2 * p2 * xn;  // dyd/dyn
    // d(xn, yn)/d(xv) = [1/z 0 −xn/z; 0 1/z −yn/z]
    (*J)(0, 0) = fx * a * iz;
    (*J)(0, 1) = fx * b * iz;
    (*J)(0, 2) = -fx * (a * xn + b * yn) * iz;
    (*J)(1, 0) = fy * b * iz;
    (*J)(1, 1) = fy * d * iz;
    (*J)(1, 2) = -fy * (b * xn + d * yn) * iz;
  }
  // True when a triangle (head frame, any winding convention n = (b−a)×(c−a)) faces this view.
  bool faces(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
             float min_cos = 0) const {
    const Eigen::Vector3f n = (b - a).cross(c - a), e = centre_in_head - (a + b + c) / 3;
    const float nn = n.norm() * e.norm();
    return nn > 0 && n.dot(e) > min_cos * nn;
  }
};

// Calls f(x, y, l0, l1, l2) for every pixel centre inside triangle (p0, p1, p2) within clip;
// l are the screen-space barycentrics (sum 1). Degenerate triangles are skipped.
template <typename F>
inline void raster_triangle(const Eigen::Vector2f& p0, const Eigen::Vector2f& p1,
                            const Eigen::Vector2f& p2, const ClipRect& clip, F&& f) {
  const float area = (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (p1.y() - p0.y());
  if (!(std::fabs(area) > 1e-8f)) return;
  const int x0 = std::max(clip.x0, int(std::ceil(std::min({p0.x(), p1.x(), p2.x()}))));
  const int x1 = std::min(clip.x1 - 1, int(std::floor(std::max({p0.x(), p1.x(), p2.x()}))));
  const int y0 = std::max(clip.y0, int(std::ceil(std::min({p0.y(), p1.y(), p2.y()}))));
  const int y1 = std::min(clip.y1 - 1, int(std::floor(std::max({p0.y(), p1.y(), p2.y()}))));
  if (x0 > x1 || y0 > y1) return;
  const float inv = 1.f / area;
  // l1 = ((p − p0) × (p2 − p0)) / area-like edge functions, linear in x and y.
  const float a1 = (p2.y() - p0.y()) * inv, b1 = -(p2.x() - p0.x()) * inv;
  const float a2 = -(p1.y() - p0.y()) * inv, b2 = (p1.x() - p0.x()) * inv;
  const float eps = -1e-5f;
  for (int y = y0; y <= y1; ++y) {
    const float dy = float(y) - p0.y();
    for (int x = x0; x <= x1; ++x) {
      const float dx = float(x) - p0.x();
      const float l1 = a1 * dx + b1 * dy, l2 = a2 * dx + b2 * dy, l0 = 1 - l1 - l2;
      if (l0 < eps || l1 < eps || l2 < eps) continue;
      f(x, y, l0, l1, l2);
    }
  }
}

// Bilinear sample of a CV_8UC3 image at (u, v) (pixel centres at integers), clamped to the
// border; BGR 0–255.
inline Eigen::Vector3f bilinear_bgr(const uint8_t* data, size_t step, int w, int h, float u,
                                    float v) {
  u = std::clamp(u, 0.f, float(w - 1));
  v = std::clamp(v, 0.f, float(h - 1));
  const int x = std::min(int(u), w - 2 < 0 ? 0 : w - 2),
            y = std::min(int(v), h - 2 < 0 ? 0 : h - 2);
  const float fx = u - float(x), fy = v - float(y);
  const int x1 = std::min(x + 1, w - 1), y1 = std::min(y + 1, h - 1);
  const uint8_t* r0 = data + size_t(y) * step;
  const uint8_t* r1 = data + size_t(y1) * step;
  Eigen::Vector3f out;
  for (int c = 0; c < 3; ++c) {
    const float top = r0[3 * x + c] + fx * (float(r0[3 * x1 + c]) - float(r0[3 * x + c]));
    const float bot = r1[3 * x + c] + fx * (float(r1[3 * x1 + c]) - float(r1[3 * x + c]));
    out[c] = top + fy * (bot - top);
  }
  return out;
}

}  // namespace mother::render
