#include "tracker/evaluation.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <vector>

#include "model/eval_truth.hpp"

namespace mother::tracker {

TruthErrors truth_errors(const model::FaceModel& model, const model::Params& params,
                         const Eigen::Isometry3d& camera_from_head, const model::TruthFrame& t) {
  TruthErrors e;
  const model::PointSet fit = model.points(params);
  Eigen::Isometry3d truth;
  truth.matrix() = t.camera_from_head;
  double sum = 0, kind_sum[3] = {0, 0, 0};
  int n = 0, kind_n[3] = {0, 0, 0};
  std::vector<Eigen::Vector3d> a, b;  // fitted, true: camera frame
  for (int i = 0; i < model::kPoints; ++i) {
    if (!fit.valid[i] || !t.points.valid[i]) continue;
    a.push_back(camera_from_head * fit.x[i]);
    b.push_back(truth * t.points.x[i]);
    const double d2 = (a.back() - b.back()).squaredNorm();
    const int kind = i < model::kBeads ? 0 : i < model::kFirstLip + model::kLipPoints ? 1 : 2;
    sum += d2, ++n;
    kind_sum[kind] += d2, ++kind_n[kind];
  }
  e.points_rmse_mm = n ? std::sqrt(sum / n) : 0;
  double* kinds[3] = {&e.beads_rmse_mm, &e.lips_rmse_mm, &e.teeth_rmse_mm};
  for (int k = 0; k < 3; ++k) *kinds[k] = kind_n[k] ? std::sqrt(kind_sum[k] / kind_n[k]) : NAN;
  e.shape_rmse_mm = NAN;
  if (n >= 3) {  // Kabsch: the rotation and translation taking a onto b in the least squares
    Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) ca += a[i], cb += b[i];
    ca /= n, cb /= n;
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i) h += (a[i] - ca) * (b[i] - cb).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
    const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
    double s2 = 0;
    for (int i = 0; i < n; ++i) s2 += (r * (a[i] - ca) + cb - b[i]).squaredNorm();
    e.shape_rmse_mm = std::sqrt(s2 / n);
  }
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
