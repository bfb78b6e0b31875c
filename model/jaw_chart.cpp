#include "model/jaw_chart.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace mother::model {

bool jaw_chart_from_lips(const PointSet& chart, const std::vector<bool>& rigid,
                         const LipChart& lips, double below_mm, double gate_mm, JawChart* out) {
  double z_lo = 1e9;
  for (int i = 9; i < 14; ++i) z_lo = std::min(z_lo, lips[i].z());  // L10..L14
  JawChart j;
  for (int b = 0; b < kBeads; ++b)
    if (chart.valid[b] && !(b < int(rigid.size()) && rigid[b]) && chart.x[b].z() < z_lo - below_mm)
      j.chin.push_back(b), j.x.push_back(chart.x[b]);
  if (j.chin.size() < 3) return false;
  j.gate_mm = gate_mm;
  *out = std::move(j);
  return true;
}

bool LtFromTeethOptions::check(std::string* why) const {
  if (min_frames < 3 || !(outlier_mm > 0) || !(min_spread_deg >= 0)) {
    if (why) *why = "need min_frames ≥ 3, outlier_mm > 0, min_spread_deg ≥ 0";
    return false;
  }
  if (!(prior_sd_x_mm > 0 && prior_sd_y_mm > 0 && prior_sd_z_mm > 0 && ray_sd_floor_mm > 0)) {
    if (why) *why = "the prior's and the rays' SDs must be > 0 mm";
    return false;
  }
  return true;
}

namespace {

// Solves Σ |P_k (R_k x + t_k − o_k)|² for x over the used rays.
Eigen::Vector3d solve(const std::vector<TeethSighting>& s, const std::vector<int>& use,
                      double* smallest_eig) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int k : use) {
    const Eigen::Matrix3d R = s[k].frame_from_chart.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = s[k].frame_from_chart.topRightCorner<3, 1>();
    const Eigen::Vector3d& d = s[k].direction;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - d * d.transpose();
    A += R.transpose() * P * R;
    b += R.transpose() * P * (s[k].origin - t);
  }
  *smallest_eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(A).eigenvalues()(0);
  return A.ldlt().solve(b);
}

double distance(const TeethSighting& s, const Eigen::Vector3d& x) {
  const Eigen::Vector3d p =
      s.frame_from_chart.topLeftCorner<3, 3>() * x + s.frame_from_chart.topRightCorner<3, 1>();
  const Eigen::Vector3d v = p - s.origin;
  return (v - s.direction * v.dot(s.direction)).norm();
}

double angle_deg(const Eigen::Matrix4d& T) { return std::atan2(T(2, 0), T(0, 0)) * 180 / M_PI; }

// The Gaussian posterior's mean: Σ |P_k (R_k x + t_k − o_k)|² / σ_ray² + |x − prior|²_Σp.
Eigen::Vector3d solve_map(const std::vector<TeethSighting>& s, const std::vector<int>& use,
                          const Eigen::Vector3d& prior, const Eigen::Vector3d& prior_sd,
                          double ray_sd) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    const double w = 1 / (prior_sd[a] * prior_sd[a]);
    A(a, a) += w, b[a] += w * prior[a];
  }
  const double w = 1 / (ray_sd * ray_sd);
  for (int k : use) {
    const Eigen::Matrix3d R = s[k].frame_from_chart.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = s[k].frame_from_chart.topRightCorner<3, 1>();
    const Eigen::Vector3d& d = s[k].direction;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - d * d.transpose();
    A += w * R.transpose() * P * R;
    b += w * R.transpose() * P * (s[k].origin - t);
  }
  return A.ldlt().solve(b);
}

LtFromTeeth lt_with_prior(const std::vector<TeethSighting>& s, const LtFromTeethOptions& o,
                          const Eigen::Vector3d& prior) {
  LtFromTeeth r;
  r.seen = int(s.size());
  const Eigen::Vector3d sd(o.prior_sd_x_mm, o.prior_sd_y_mm, o.prior_sd_z_mm);
  auto inliers = [&](const Eigen::Vector3d& x) {
    std::vector<int> in;
    for (size_t k = 0; k < s.size(); ++k)
      if (distance(s[k], x) <= o.outlier_mm) in.push_back(int(k));
    return in;
  };
  // Consensus: each ray with the prior proposes; the most supported proposal wins (ties: the
  // first, for determinism).
  std::vector<int> best;
  for (size_t k = 0; k < s.size(); ++k) {
    const std::vector<int> in = inliers(solve_map(s, {int(k)}, prior, sd, o.ray_sd_floor_mm));
    if (in.size() > best.size()) best = in;
  }
  Eigen::Vector3d x = prior;
  double ray_sd = o.ray_sd_floor_mm;
  for (int round = 0; round < 5 && int(best.size()) >= o.min_frames; ++round) {
    x = solve_map(s, best, prior, sd, ray_sd);
    double s2 = 0;
    for (int k : best) s2 += std::pow(distance(s[k], x), 2);
    ray_sd = std::max(o.ray_sd_floor_mm, std::sqrt(s2 / best.size()));
    const std::vector<int> in = inliers(x);
    if (in == best) break;
    best = in;
  }
  if (int(best.size()) < o.min_frames) {
    r.why = "the lower teeth were seen in " + std::to_string(best.size()) +
            " frames that agree (of " + std::to_string(s.size()) + "): LT needs " +
            std::to_string(o.min_frames);
    return r;
  }
  double lo = 1e9, hi = -1e9, s2 = 0;
  for (int k : best) {
    const double a = angle_deg(s[k].frame_from_chart);
    lo = std::min(lo, a), hi = std::max(hi, a);
    s2 += std::pow(distance(s[k], x), 2);
  }
  r.used = int(best.size());
  r.rms_mm = std::sqrt(s2 / best.size());
  r.spread_deg = hi - lo;
  r.lt_in_chart = x;
  r.ok = true;
  return r;
}

}  // namespace

LtFromTeeth lt_from_teeth(const std::vector<TeethSighting>& s, const LtFromTeethOptions& o,
                          const Eigen::Vector3d* prior) {
  LtFromTeeth r;
  r.seen = int(s.size());
  if (!o.check(&r.why)) return r;
  if (prior) return lt_with_prior(s, o, *prior);
  std::vector<int> use(s.size());
  for (size_t k = 0; k < s.size(); ++k) use[k] = int(k);
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int round = 0; round < 5; ++round) {
    if (int(use.size()) < o.min_frames) {
      r.why = "the lower teeth were seen in " + std::to_string(use.size()) + " frames (kept) of " +
              std::to_string(s.size()) + ": LT needs " + std::to_string(o.min_frames);
      return r;
    }
    double eig = 0;
    x = solve(s, use, &eig);
    if (!(eig > 1e-6)) {
      r.why = "the teeth rays do not cross (the jaw barely moved between the frames)";
      return r;
    }
    std::vector<int> keep;
    for (int k : use)
      if (distance(s[k], x) <= o.outlier_mm) keep.push_back(k);
    if (keep.size() == use.size()) break;
    use = keep;
  }
  double lo = 1e9, hi = -1e9, s2 = 0;
  for (int k : use) {
    const double a = angle_deg(s[k].frame_from_chart);
    lo = std::min(lo, a), hi = std::max(hi, a);
    s2 += std::pow(distance(s[k], x), 2);
  }
  r.used = int(use.size());
  r.rms_mm = use.empty() ? 0 : std::sqrt(s2 / use.size());
  r.spread_deg = hi - lo;
  if (r.spread_deg < o.min_spread_deg) {
    r.why = "the jaw turned by only " + std::to_string(r.spread_deg) +
            "° across the frames where the teeth show: LT's depth is not determined";
    return r;
  }
  r.lt_in_chart = x;
  r.ok = true;
  return r;
}

}  // namespace mother::model
