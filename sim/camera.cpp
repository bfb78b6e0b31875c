#include "sim/camera.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

namespace mother::sim {

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& xn) const {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d target((px.x() - cx) / fx, (px.y() - cy) / fy);
  Eigen::Vector2d x = target;
  // Newton on f(x) = distort(x) - target with a numeric Jacobian: converges in a few steps for
  // the small, monotonic distortions check() admits.
  for (int it = 0; it < 20; ++it) {
    Eigen::Vector2d f = distort(x) - target;
    if (f.squaredNorm() < 1e-26) break;
    const double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(x + Eigen::Vector2d(h, 0)) - distort(x - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (distort(x + Eigen::Vector2d(0, h)) - distort(x - Eigen::Vector2d(0, h))) / (2 * h);
    x -= J.inverse() * f;
  }
  return x;
}

bool CameraModel::project(const Eigen::Vector3d& p, Eigen::Vector2d* px) const {
  if (!(p.z() > 1e-6)) return false;
  Eigen::Vector2d d = distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  *px = Eigen::Vector2d(fx * d.x() + cx, fy * d.y() + cy);
  return true;
}

CameraModel CameraModel::resized(int w, int h) const {
  CameraModel c = *this;
  const double sx = double(w) / width, sy = double(h) / height;
  c.width = w;
  c.height = h;
  c.fx = fx * sx;
  c.fy = fy * sy;
  // Pixel centres: u' + 0.5 = s (u + 0.5).
  c.cx = (cx + 0.5) * sx - 0.5;
  c.cy = (cy + 0.5) * sy - 0.5;
  return c;
}

bool CameraModel::check(std::string* why) const {
  std::ostringstream e;
  if (width < 16 || width > 4096 || height < 16 || height > 4096 || width % 2)
    e << "image size " << width << "x" << height << " outside 16..4096 (width even); ";
  if (!(fx > 0.2 * width && fx < 10 * width) || !(fy > 0.2 * width && fy < 10 * width))
    e << "focal length fx=" << fx << " fy=" << fy << " implausible for width " << width << "; ";
  if (!(cx > 0 && cx < width && cy > 0 && cy < height))
    e << "principal point (" << cx << "," << cy << ") outside the image; ";
  if (std::abs(k1) > 0.5 || std::abs(k2) > 0.5 || std::abs(k3) > 0.5 || std::abs(p1) > 0.02 ||
      std::abs(p2) > 0.02)
    e << "distortion coefficients too large (|k| ≤ 0.5, |p| ≤ 0.02); ";
  if (e.tellp() == 0) {
    // Radial monotonicity up to 1.2x the image half-diagonal, so undistort() is well posed.
    const double rmax =
        1.2 * std::hypot(std::max(cx, width - cx) / fx, std::max(cy, height - cy) / fy);
    double prev = 0;
    for (int i = 1; i <= 200; ++i) {
      const double r = rmax * i / 200, r2 = r * r;
      const double rd = r * (1 + r2 * (k1 + r2 * (k2 + r2 * k3)));
      if (rd <= prev) {
        e << "radial distortion is not monotonic inside the image; ";
        break;
      }
      prev = rd;
    }
  }
  if (e.tellp() == 0) return true;
  if (why) {
    *why = e.str();
    why->resize(why->size() - 2);
  }
  return false;
}

}  // namespace mother::sim
