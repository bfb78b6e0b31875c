#include "model/eval_truth.hpp"
#include "tracker/evaluation.hpp"

#include <algorithm>
#include <cmath>

namespace mother::tracker {

TruthErrors truth_errors(const model::FaceModel& model, const model::Params& params,
                         const Eigen::Isometry3d& camera_from_head, const model::TruthFrame& t) {
  TruthErrors e;
  const model::PointSet fit = model.points(params);
  Eigen::Isometry3d truth;
  truth.matrix() = t.camera_from_head;
  double sum = 0;
  int n = 0;
  for (int i = 0; i < model::kPoints; ++i) {
    if (!fit.valid[i] || !t.points.valid[i]) continue;
    sum += (camera_from_head * fit.x[i] - truth * t.points.x[i]).squaredNorm();
    ++n;
  }
  e.points_rmse_mm = n ? std::sqrt(sum / n) : 0;
  const Eigen::Matrix3d dR = camera_from_head.linear().transpose() * truth.linear();
  e.rot_err_deg = Eigen::AngleAxisd(dR).angle() * 180.0 / M_PI;
  e.trans_err_mm = (camera_from_head.translation() - truth.translation()).norm();
  return e;
}

FitState oracle_state(const model::FaceModel& model, const model::TruthFrame& t) {
  FitState s;
  s.camera_from_head.matrix() = t.camera_from_head;
  s.params = model.fit(t.points);
  return s;
}

FitState neutral_state(const model::TruthFrame& t) {
  FitState s;
  s.camera_from_head.matrix() = t.camera_from_head;
  return s;
}

std::vector<double> training_rms(FrameFitter* fitter, const model::FaceModel& model,
                                 const std::vector<cv::Mat>& bgr,
                                 const std::vector<render::FramePoints>& points) {
  std::vector<double> out(points.size(), NAN);
  for (size_t i = 0; i < points.size() && i < bgr.size(); ++i) {
    if (!points[i].camera_from_head || bgr[i].empty()) continue;
    FitState s;
    s.params = model.fit(points[i].points);
    s.camera_from_head = *points[i].camera_from_head;
    fitter->set_frame(bgr[i]);
    out[i] = fitter->evaluate(&s, true).rms;
  }
  return out;
}

Summary summarise(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  Summary s;
  s.count = int(v.size());
  if (v.empty()) return s;
  double sum = 0, sq = 0;
  for (double x : v) sum += x, sq += x * x;
  s.mean = sum / v.size();
  s.std = std::sqrt(std::max(0.0, sq / v.size() - s.mean * s.mean));
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v[std::min(v.size() - 1, size_t(f * (v.size() - 1) + 0.5))]; };
  s.median = q(0.5);
  s.p95 = q(0.95);
  s.max = v.back();
  return s;
}

}  // namespace mother::tracker
