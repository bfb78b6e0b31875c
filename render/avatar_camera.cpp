// render/avatar_camera.cpp — the virtual frontal camera of the avatar.
#include "render/avatar_camera.hpp"

#include <algorithm>
#include <cmath>

#include "model/mesh.hpp"

namespace mother::render {

bool AvatarCameraOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (width < 16 || width > 4096 || height < 16 || height > 4096 || width % 2 || height % 2)
    return bad("width and height must be even, in 16..4096");
  if (!(fov_deg >= 5 && fov_deg <= 90)) return bad("fov_deg must be in [5, 90]");
  if (!(fill >= 0.1 && fill <= 1)) return bad("fill must be in [0.1, 1]");
  if (!(std::abs(yaw_deg) <= 90)) return bad("yaw_deg must be in [-90, 90]");
  if (!(std::abs(pitch_deg) <= 60)) return bad("pitch_deg must be in [-60, 60]");
  return true;
}

AvatarCamera AvatarCamera::frontal(const model::FaceModel& model, const AvatarCameraOptions& o) {
  AvatarCamera c;
  c.width = o.width;
  c.height = o.height;
  c.mirror = o.mirror;
  c.fy = c.fx = 0.5 * o.height / std::tan(0.5 * o.fov_deg * M_PI / 180);
  c.cx = 0.5 * o.width - 0.5;
  c.cy = 0.5 * o.height - 0.5;
  // Bounding box of the mean mesh (all vertices that exist).
  const model::PointSet mean = model.points(model::Params::Zero());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (int i = 0; i < model::kPoints; ++i) {
    if (!mean.valid[size_t(i)]) continue;
    lo = lo.cwiseMin(mean.x[size_t(i)]);
    hi = hi.cwiseMax(mean.x[size_t(i)]);
  }
  if (lo.x() > hi.x()) lo = Eigen::Vector3d(-50, -60, -80), hi = Eigen::Vector3d(10, 60, 40);
  if (o.symmetric) hi.y() = std::max(std::abs(lo.y()), std::abs(hi.y())), lo.y() = -hi.y();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  // Viewing direction: from the face toward the camera.
  const double yaw = o.yaw_deg * M_PI / 180, pitch = o.pitch_deg * M_PI / 180;
  const Eigen::Vector3d back(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                             std::sin(pitch));
  // Extent across the view: the larger of the box's vertical and horizontal spans, so the face
  // fits either way; distance so it spans `fill` of the image height.
  const Eigen::Vector3d ext = hi - lo;
  const double span = std::max({ext.z(), ext.y() * o.height / double(o.width), 20.0});
  const double dist = c.fy * span / (o.fill * o.height) + 0.5 * ext.x();
  const Eigen::Vector3d eye = centre + dist * back;
  const Eigen::Vector3d z = -back;  // camera forward
  Eigen::Vector3d y = -(Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(z) * z);
  y.normalize();                         // down
  const Eigen::Vector3d x = y.cross(z);  // right
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  c.camera_from_head.linear() = R;
  c.camera_from_head.translation() = -R * eye;
  const double radius = 0.5 * ext.norm() + 40;  // the mouth parts reach behind the beads
  c.znear_mm = std::max(1.0, dist - radius - 50);
  c.zfar_mm = dist + radius + 100;
  return c;
}

calib::Rig AvatarCamera::rig() const {
  calib::Rig r;
  r.image_size = cv::Size(width, height);
  r.K = cv::Matx33d(fx, 0, cx, 0, fy, cy, 0, 0, 1);
  r.dist = cv::Vec<double, 5>(0, 0, 0, 0, 0);
  r.split.direct = {0, 0, width, height};
  r.split.mirror = {0, 0, 2, 2};
  r.split.flip_mirror = true;
  // A mirror behind the camera (n toward −z, d > 0): nothing in front is reflected into view.
  r.mirror_normal = Eigen::Vector3d(0, 0, -1);
  r.mirror_distance_mm = 1;
  return r;
}

Eigen::Matrix4f AvatarCamera::gl_view() const {
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(1, 1) = -1;  // OpenCV y down, z forward → GL y up, z backward
  flip(2, 2) = -1;
  return (flip * camera_from_head.matrix()).cast<float>();
}

Eigen::Matrix4f AvatarCamera::gl_projection() const {
  // Clip coordinates from GL view coordinates such that pixel centres land where OpenCV's
  // u = fx x/z + cx puts them (see the header); the constant terms vanish for the centred
  // principal point but are kept for clarity.
  const double W = width, H = height, n = znear_mm, f = zfar_mm;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2 * fx / W;
  P(0, 2) = 1 - (2 * cx + 1) / W;
  P(1, 1) = 2 * fy / H;
  P(1, 2) = -(1 - (2 * cy + 1) / H);
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2 * f * n / (f - n);
  P(3, 2) = -1;
  if (mirror) P.row(0) *= -1;
  return P.cast<float>();
}

bool AvatarCamera::project(const Eigen::Vector3d& x_in_head, Eigen::Vector2d* px) const {
  const Eigen::Vector3d xc = camera_from_head * x_in_head;
  if (xc.z() <= 1e-6) return false;
  double u = fx * xc.x() / xc.z() + cx;
  const double v = fy * xc.y() / xc.z() + cy;
  if (mirror) u = width - 1 - u;
  *px = Eigen::Vector2d(u, v);
  return true;
}

}  // namespace mother::render
