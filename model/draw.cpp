#include "model/draw.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mother::model {
namespace {

cv::Point2f to_px(const Eigen::Vector3d& x, OrthoView v, int size, double s,
                  const Eigen::Vector3d& c) {
  const double h = v == OrthoView::kFront ? x.y() - c.y() : x.x() - c.x();
  return {float(size / 2 + s * h), float(size / 2 - s * (x.z() - c.z()))};
}

}  // namespace

cv::Mat draw_mesh(const Topology& t, const PointSet& p, OrthoView view, int size, double s,
                  const Eigen::Vector3d& c) {
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto v = mesh_vertices(t, p);
  auto line = [&](int a, int b, cv::Scalar col) {
    if (!v[a].allFinite() || !v[b].allFinite()) return;
    cv::line(img, to_px(v[a], view, size, s, c), to_px(v[b], view, size, s, c), col, 1,
             cv::LINE_AA);
  };
  for (const auto& tr : t.skin)
    for (int k = 0; k < 3; ++k) line(tr[k], tr[(k + 1) % 3], cv::Scalar(150, 150, 150));
  for (const auto& tr : t.sewing)
    for (int k = 0; k < 3; ++k) line(tr[k], tr[(k + 1) % 3], cv::Scalar(120, 170, 120));
  for (const auto& q : t.quads)
    for (int k = 0; k < 4; ++k) line(q[k], q[(k + 1) % 4], cv::Scalar(200, 60, 30));
  for (int i = 0; i < kPoints; ++i) {
    if (!p.valid[i]) continue;
    const cv::Scalar col = i < kBeads ? cv::Scalar(0, 160, 0)
                           : i < kUT  ? cv::Scalar(200, 0, 0)
                                      : cv::Scalar(0, 0, 220);
    cv::circle(img, to_px(p.x[i], view, size, s, c), 2, col, cv::FILLED, cv::LINE_AA);
  }
  return img;
}

cv::Mat draw_parameter_extremes(const FaceModel& m, int param, double k, int size) {
  const PointSet mean = PointSet::from_flat(m.mean);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (int i = 0; i < kPoints; ++i)
    if (mean.valid[i]) lo = lo.cwiseMin(mean.x[i]), hi = hi.cwiseMax(mean.x[i]);
  const Eigen::Vector3d c = (lo + hi) / 2;
  const double extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z(), 1.0});
  const double s = 0.8 * size / extent;
  cv::Mat out(size + 28, 4 * size, CV_8UC3, cv::Scalar(255, 255, 255));
  int col = 0;
  for (OrthoView v : {OrthoView::kFront, OrthoView::kProfile})
    for (double sign : {-1.0, 1.0}) {
      Params p = Params::Zero();
      p[param] = sign * k;
      draw_mesh(m.topology, m.points(p), v, size, s, c)
          .copyTo(out(cv::Rect(col * size, 28, size, size)));
      char cap[96];
      std::snprintf(cap, sizeof cap, "%s %s %+.0f", parameter_names()[param].c_str(),
                    v == OrthoView::kFront ? "front" : "profile", sign * k);
      cv::putText(out, cap, {col * size + 6, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      ++col;
    }
  return out;
}

}  // namespace mother::model
