#include "tests/calib/synth_util.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace mother::synth {

calib::Rig make_rig(double angle_deg, double distance_mm) {
  calib::Rig r;
  r.image_size = {640, 480};
  r.K = cv::Matx33d(650, 0, 321.3, 0, 652, 238.2, 0, 0, 1);
  r.dist = cv::Vec<double, 5>(-0.06, 0.04, 0.0008, -0.0005, 0);
  r.split = capture::SplitGeometry::halves(640, 480);
  const double a = angle_deg * M_PI / 180;
  r.mirror_normal = Eigen::Vector3d(std::cos(a), 0, std::sin(a));
  r.mirror_distance_mm = distance_mm;
  return r;
}

namespace {

calib::TagGeometry tag(int id, Eigen::Vector3d c, Eigen::Vector3d x, Eigen::Vector3d y, double s) {
  calib::TagGeometry g;
  g.id = id;
  g.size_mm = s;
  const double sx[4] = {-1, 1, 1, -1}, sy[4] = {1, 1, -1, -1};
  x.normalize();
  y.normalize();
  for (int k = 0; k < 4; ++k) g.corners_in_target[k] = c + s / 2 * (sx[k] * x + sy[k] * y);
  return g;
}

}  // namespace

calib::TargetLayout make_layout(bool bevel) {
  calib::TargetLayout L;
  L.tag_size_mm = 20;
  L.source = "synthetic";
  const double s = 20, p = 30;
  int id = 0;
  // Front face z = −30, outward −z: tag x = +x, y = +y (3 × 2 tags).
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c)
      L.tags.push_back(tag(id++, {-70 + c * p, -15 + r * p, -30}, {1, 0, 0}, {0, 1, 0}, s));
  // Side face x = +30, outward +x: tag x = +z, y = +y (2 × 2 tags).
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c)
      L.tags.push_back(tag(id++, {30, -15 + r * p, 5 + c * p}, {0, 0, 1}, {0, 1, 0}, s));
  // Bevel between them, outward (1, 0, −1)/√2: seen in both views.
  if (bevel)
    for (int r = 0; r < 2; ++r)
      L.tags.push_back(tag(id++, {10, -15 + r * p, -12}, {1, 0, 1}, {0, 1, 0}, s));
  Eigen::Affine3d tfh =
      Eigen::Translation3d(5, -20, 40) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX());
  L.target_from_head = tfh.matrix();
  return L;
}

Scene make_scene(const calib::Rig& rig, const calib::TargetLayout& layout, int n, double noise_px,
                 unsigned seed, double rot_deg) {
  Scene s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> N(0, 1);
  const Eigen::Vector3d virtual_centre = 2 * rig.mirror_distance_mm * rig.mirror_normal;
  for (int i = 0; i < n; ++i) {
    const double r = rot_deg * M_PI / 180;
    Eigen::Affine3d T = Eigen::Translation3d(-60 + 40 * U(rng), 30 * U(rng), 560 + 60 * U(rng)) *
                        Eigen::AngleAxisd(r * U(rng) - 0.1, Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(r * U(rng), Eigen::Vector3d::UnitX()) *
                        Eigen::AngleAxisd(r * U(rng), Eigen::Vector3d::UnitZ());
    calib::FrameTags f;
    f.index = i;
    for (const calib::TagGeometry& g : layout.tags) {
      const Eigen::Vector3d c = T * g.center(), nrm = T.linear() * g.normal();
      for (int view = 0; view < 2; ++view) {
        const Eigen::Vector3d eye = view == 0 ? Eigen::Vector3d::Zero() : virtual_centre;
        if (nrm.dot((eye - c).normalized()) < 0.25) continue;  // seen too obliquely or from behind
        calib::TagDetection d;
        d.view = view == 0 ? calib::TagView::kDirect : calib::TagView::kMirror;
        d.id = g.id;
        d.sharpness = 100;
        bool ok = true;
        for (int k = 0; k < 4; ++k) {
          calib::Rig::Projection p = rig.project(T * g.corners_in_target[k]);
          ok = ok && (view == 0 ? p.direct_valid : p.mirror_valid);
          cv::Point2d q = view == 0 ? p.direct : p.mirror;
          d.corners[k] = q + cv::Point2d(noise_px * N(rng), noise_px * N(rng));
        }
        if (ok) f.tags.push_back(d);
      }
    }
    s.frames.push_back(f);
    s.camera_from_target.push_back(T.matrix());
  }
  return s;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
}

void pose_error(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, double* rot_deg, double* t_mm) {
  Eigen::Matrix3d R = a.topLeftCorner<3, 3>().transpose() * b.topLeftCorner<3, 3>();
  *rot_deg = Eigen::AngleAxisd(R).angle() * 180 / M_PI;
  *t_mm = (a.block<3, 1>(0, 3) - b.block<3, 1>(0, 3)).norm();
}

}  // namespace mother::synth
