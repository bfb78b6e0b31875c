#include "model/jaw.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

namespace mother::model {
namespace {

constexpr int kOpen = 0, kAdvance = 4;  // parameter indices (see guided_pca.hpp)
constexpr double kPriorSigmaMm = 40;

// Unknowns: cx, cz, a_open, a_adv (rad), b_open, b_adv (mm), LT at p = 0 (x, z): the mean LT
// of a rotating jaw lies inside the arc, so the rest position is fitted, not averaged.
constexpr int kU = 8;
using VecU = Eigen::Matrix<double, kU, 1>;

Eigen::Vector3d predict(const VecU& u, double y, double p1, double p5) {
  const double th = u(2) * p1 + u(3) * p5, t = u(4) * p1 + u(5) * p5;
  const double c = std::cos(th), s = std::sin(th);
  const double dx = u(6) - u(0), dz = u(7) - u(1);
  return {u(0) + c * dx + s * dz + t, y, u(1) - s * dx + c * dz};
}

}  // namespace

Eigen::Matrix4d JawKinematics::head_from_rest(const Eigen::Matrix<double, 6, 1>& p) const {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle_rad(p), axis).toRotationMatrix();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = R;
  m.topRightCorner<3, 1>() = condyle_in_head - R * condyle_in_head + advance_mm(p) * advance_dir;
  return m;
}

bool fit_jaw(const std::vector<Eigen::Vector3d>& lt, const Eigen::MatrixXd& params,
             JawKinematics* out, std::string* why) {
  const int N = int(lt.size());
  if (N < 4 || params.rows() != N || params.cols() != 6) {
    if (why) *why = "jaw fit: need LT and 6 parameters for at least 4 postures";
    return false;
  }
  Eigen::Vector3d rest = Eigen::Vector3d::Zero();
  for (const auto& p : lt) rest += p;
  rest /= N;  // parameters are zero-mean, so the mean LT is the rest posture's (to first order)
  const Eigen::Vector2d prior(rest.x() - 90, rest.z() + 20);
  VecU u;
  u << prior.x(), prior.y(), 0, 0, 0, 0, rest.x(), rest.z();
  // Linear start for the slopes: LT displacement ≈ (R'(0)(rest − C)) θ + t e_x.
  {
    Eigen::MatrixXd A(2 * N, 4);
    Eigen::VectorXd b(2 * N);
    const double dx = rest.x() - u(0), dz = rest.z() - u(1);
    for (int i = 0; i < N; ++i) {
      const double p1 = params(i, kOpen), p5 = params(i, kAdvance);
      A.row(2 * i) << dz * p1, dz * p5, p1, p5;
      A.row(2 * i + 1) << -dx * p1, -dx * p5, 0, 0;
      b(2 * i) = lt[i].x() - rest.x();
      b(2 * i + 1) = lt[i].z() - rest.z();
    }
    u.segment<4>(2) = A.colPivHouseholderQr().solve(b);
  }
  auto residual = [&](const VecU& v) {
    Eigen::VectorXd r(2 * N + 2);
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d q = predict(v, rest.y(), params(i, kOpen), params(i, kAdvance));
      r(2 * i) = q.x() - lt[i].x();
      r(2 * i + 1) = q.z() - lt[i].z();
    }
    r(2 * N) = (v(0) - prior.x()) / kPriorSigmaMm;
    r(2 * N + 1) = (v(1) - prior.y()) / kPriorSigmaMm;
    return r;
  };
  double lambda = 1e-3;
  Eigen::VectorXd r = residual(u);
  for (int it = 0; it < 200; ++it) {
    Eigen::MatrixXd J(r.size(), kU);
    for (int k = 0; k < kU; ++k) {
      VecU v = u;
      const double h = (k < 2 || k >= 6) ? 1e-4 : 1e-7;
      v(k) += h;
      J.col(k) = (residual(v) - r) / h;
    }
    const Eigen::MatrixXd H = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::MatrixXd Hd = H;
      Hd.diagonal() *= 1 + lambda;
      const VecU step = -Hd.ldlt().solve(g);
      const VecU v = u + step;
      const Eigen::VectorXd rv = residual(v);
      if (rv.squaredNorm() < r.squaredNorm()) {
        improved = true;
        const double gain = r.squaredNorm() - rv.squaredNorm();
        u = v, r = rv, lambda = std::max(lambda / 3, 1e-9);
        if (gain < 1e-14) it = 1000;
      } else {
        lambda *= 4;
      }
    }
    if (!improved) break;
  }
  JawKinematics j;
  j.condyle_in_head = Eigen::Vector3d(u(0), 0, u(1));
  j.rad_per_param.setZero();
  j.mm_per_param.setZero();
  // predict()'s rotation (x' = c x + s z, z' = −s x + c z) is AngleAxis(θ, +y).
  j.rad_per_param(kOpen) = u(2);
  j.rad_per_param(kAdvance) = u(3);
  j.mm_per_param(kOpen) = u(4);
  j.mm_per_param(kAdvance) = u(5);
  j.lt_rest = Eigen::Vector3d(u(6), rest.y(), u(7));
  double s = 0;
  for (int i = 0; i < N; ++i) s += r(2 * i) * r(2 * i) + r(2 * i + 1) * r(2 * i + 1);
  j.rms_mm = std::sqrt(s / N);
  *out = j;
  return true;
}

}  // namespace mother::model
