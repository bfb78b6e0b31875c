// model/lip_mirror_depth.cpp — the outer lip contours' depth from the mirror (profile) view
// (model/lips.hpp, mirror_contour_depth and LipOptions::mirror_depth).
#include <algorithm>
#include <cmath>
#include <vector>

#include "model/lips.hpp"
#include "model/lips_internal.hpp"

namespace mother::model {
namespace {

// The virtual (mirror) camera's side of the face: the sign of its centre's head y.
double mirror_side(const calib::Rig& rig, const Eigen::Matrix4d& cfh) {
  const Eigen::Vector3d c_cam = 2 * rig.mirror_distance_mm * rig.mirror_normal;
  const Eigen::Matrix3d R = cfh.topLeftCorner<3, 3>().transpose();  // head_from_camera
  const Eigen::Vector3d c = R * (c_cam - cfh.topRightCorner<3, 1>());
  return c.y() >= 0 ? 1.0 : -1.0;
}

}  // namespace

namespace {

bool back_edge(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh, double y,
               double z, double x_guess, const LipOptions& o, double* x) {
  const double yn = std::abs(y) * mirror_side(rig, cfh);  // the side the mirror sees
  const double x_front = x_guess + o.mirror_gate_mm + o.edge_window_mm;
  const double x_back = x_guess - o.mirror_gate_mm - o.edge_window_mm;
  const int n = int((x_front - x_back) / o.step_mm) + 1;
  std::vector<double> b(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const calib::Rig::Projection pr =
        rig.project(apply_transform(cfh, Eigen::Vector3d(x_front - k * o.step_mm, yn, z)));
    if (!pr.mirror_valid) return false;
    b[size_t(k)] = detail::blueness_at(bgr, pr.mirror);
  }
  // Back edges of lip runs (front to back: lip, then not), the one nearest the guess.
  const int min_run = std::max(2, int(std::lround(o.min_run_mm / o.step_mm)));
  const int win = std::max(2, int(std::lround(o.edge_window_mm / o.step_mm)));
  double best = 1e9, best_x = 0;
  for (int k = 0; k < n; ++k) {
    if (b[size_t(k)] <= o.min_blueness) continue;
    int e = k;
    while (e + 1 < n && b[size_t(e + 1)] > o.min_blueness) ++e;
    if (e - k + 1 >= min_run && e + 1 < n) {
      const double xe = x_front - detail::crossing(b, e, false, win) * o.step_mm;
      if (std::abs(xe - x_guess) < best) best = std::abs(xe - x_guess), best_x = xe;
    }
    k = e;
  }
  if (best > o.mirror_gate_mm) return false;
  *x = best_x;
  return true;
}

}  // namespace

bool mirror_contour_depth(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh,
                          double y, double z, double x_guess, const LipOptions& o, double* x) {
  if (!rig.has_mirror()) return false;
  // The edge at the point's height and half a millimetre above and below: where the border runs
  // level in profile the edge slides far with a small error of height (the direct view's), and
  // the sighting is refused; else the middle of the three.
  double xs[3];
  for (int k = 0; k < 3; ++k)
    if (!back_edge(bgr, rig, cfh, y, z + 0.5 * (k - 1), x_guess, o, &xs[k])) return false;
  if (std::abs(xs[2] - xs[0]) > o.mirror_max_slide_mm) return false;
  *x = std::max(std::min(xs[0], xs[1]), std::min(std::max(xs[0], xs[1]), xs[2]));
  return true;
}

bool LipModel::uses_mirror_depth(int i) {
  return i == 2 || i == 3 || i == 7 || i == 8 || i == 9 || i == 13;
}

}  // namespace mother::model
