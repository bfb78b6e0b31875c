// model/lip_mirror_depth.cpp — the outer lip contours' depth from the mirror (profile) view
// (model/lips.hpp, mirror_contour_depth; used by central_lip_chart, model/corpus_chart.cpp).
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

// The lip edge on the line (x, y, z) nearest x_guess: the back edge of a blue run (front to
// back: lip, then not) or, `front`, its front edge (not, then lip).
bool edge_at(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh, double y,
             double z, double x_guess, bool front, const LipOptions& o, double* x) {
  const double x_front = x_guess + o.mirror_gate_mm + o.edge_window_mm;
  const double x_back = x_guess - o.mirror_gate_mm - o.edge_window_mm;
  const int n = int((x_front - x_back) / o.step_mm) + 1;
  std::vector<double> b(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const calib::Rig::Projection pr =
        rig.project(apply_transform(cfh, Eigen::Vector3d(x_front - k * o.step_mm, y, z)));
    if (!pr.mirror_valid) return false;
    b[size_t(k)] = detail::blueness_at(bgr, pr.mirror);
  }
  const int min_run = std::max(2, int(std::lround(o.min_run_mm / o.step_mm)));
  const int win = std::max(2, int(std::lround(o.edge_window_mm / o.step_mm)));
  double best = 1e9, best_x = 0;
  for (int k = 0; k < n; ++k) {
    if (b[size_t(k)] <= o.min_blueness) continue;
    int e = k;
    while (e + 1 < n && b[size_t(e + 1)] > o.min_blueness) ++e;
    if (e - k + 1 >= min_run && (front ? k > 0 : e + 1 < n)) {
      const double xe = x_front - (front ? detail::crossing(b, k, true, win)
                                         : detail::crossing(b, e, false, win)) *
                                      o.step_mm;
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
                          double y, double z, double x_guess, MirrorEdge edge, const LipOptions& o,
                          double* x) {
  if (!rig.has_mirror() || edge == MirrorEdge::kNone) return false;
  // Three heights: a back edge at the point's height and half a millimetre above and below;
  // a front edge (the midline's border, on the profile's silhouette) 0.3, 0.6 and 0.9 mm inside
  // the lip (at the border's own height the silhouette is half skin). Where the edge slides
  // more than mirror_max_slide_mm over them (a border level in profile: a small error of height
  // moves it far) the sighting is refused; else the middle of the three.
  const double yn = std::abs(y) * mirror_side(rig, cfh);  // the side the mirror sees
  double xs[3];
  for (int k = 0; k < 3; ++k) {
    const double zk = edge == MirrorEdge::kBack         ? z + 0.5 * (k - 1)
                      : edge == MirrorEdge::kFrontUpper ? z - 0.3 * (k + 1)
                                                        : z + 0.3 * (k + 1);
    if (!edge_at(bgr, rig, cfh, yn, zk, x_guess, edge != MirrorEdge::kBack, o, &xs[k]))
      return false;
  }
  if (std::abs(xs[2] - xs[0]) > o.mirror_max_slide_mm) return false;
  *x = std::max(std::min(xs[0], xs[1]), std::min(std::max(xs[0], xs[1]), xs[2]));
  return true;
}

MirrorEdge LipModel::mirror_edge(int i) {
  if (i == 2 || i == 3 || i == 7 || i == 8 || i == 9 || i == 13) return MirrorEdge::kBack;
  if (i == 5) return MirrorEdge::kFrontUpper;   // L06
  if (i == 11) return MirrorEdge::kFrontLower;  // L12
  return MirrorEdge::kNone;
}

}  // namespace mother::model
