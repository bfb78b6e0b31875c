#include "model/incisors.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "model/measure.hpp"

namespace mother::model {
namespace {

bool fail(std::string* why, const std::string& m) {
  if (why) *why = m;
  return false;
}

double brightness(const cv::Vec3b& p) { return std::min({p[0], p[1], p[2]}); }
bool is_tooth(const cv::Vec3b& p, const IncisorOptions& o) {
  return brightness(p) >= o.min_brightness &&
         std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) <= o.max_chroma;
}

}  // namespace

bool IncisorOptions::check(std::string* why) const {
  if (!(chin_below_mm >= 0)) return fail(why, "chin_below_mm must be ≥ 0");
  if (!(min_brightness > 0 && min_brightness < 255)) return fail(why, "min_brightness: 1..254");
  if (!(max_chroma > 0)) return fail(why, "max_chroma must be > 0");
  if (!(max_jump_mm > 0)) return fail(why, "max_jump_mm must be > 0");
  if (!(chin_gate_mm > 0)) return fail(why, "chin_gate_mm must be > 0");
  if (min_run_px < 1 || max_gap_px < 0) return fail(why, "min_run_px ≥ 1, max_gap_px ≥ 0");
  return true;
}

bool jaw_chart_from(const PointSet& chart, const std::vector<bool>& rigid, const IncisorOptions& o,
                    JawChart* out) {
  if (!chart.valid[kLT]) return false;
  JawChart j;
  j.lt = chart.x[kLT];
  for (int b = 0; b < kBeads; ++b)
    if (chart.valid[b] && !(b < int(rigid.size()) && rigid[b]) &&
        chart.x[b].z() < j.lt.z() - o.chin_below_mm)
      j.chin.push_back(b), j.x.push_back(chart.x[b]);
  if (j.chin.size() < 3) return false;
  j.gate_mm = o.chin_gate_mm;
  *out = std::move(j);
  return true;
}

namespace {

// Least-squares 2D rigid motion (x, z) → R (x, z) + t as a 3D transform leaving y alone.
Eigen::Matrix4d rigid_xz(const std::vector<Eigen::Vector2d>& a,
                         const std::vector<Eigen::Vector2d>& b, const std::vector<int>& use) {
  Eigen::Vector2d ca = Eigen::Vector2d::Zero(), cb = Eigen::Vector2d::Zero();
  for (int i : use) ca += a[i], cb += b[i];
  ca /= double(use.size()), cb /= double(use.size());
  double sc = 0, ss = 0;  // angle from the cross-covariance
  for (int i : use) {
    const Eigen::Vector2d p = a[i] - ca, q = b[i] - cb;
    sc += p.dot(q), ss += p.x() * q.y() - p.y() * q.x();
  }
  const double th = std::atan2(ss, sc), co = std::cos(th), si = std::sin(th);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 0) = co, T(0, 2) = -si, T(2, 0) = si, T(2, 2) = co;
  const Eigen::Vector2d t =
      cb - Eigen::Vector2d(co * ca.x() - si * ca.y(), si * ca.x() + co * ca.y());
  T(0, 3) = t.x(), T(2, 3) = t.y();
  return T;
}

double err_xz(const Eigen::Matrix4d& T, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::hypot(T(0, 0) * a.x() + T(0, 2) * a.y() + T(0, 3) - b.x(),
                    T(2, 0) * a.x() + T(2, 2) * a.y() + T(2, 3) - b.y());
}

}  // namespace

bool jaw_from_chin(const JawChart& c, const PointSet& f, Eigen::Matrix4d* frame_from_chart) {
  // The mandible moves in the mid-sagittal plane (a rotation about the condyle axis, parallel
  // to y, plus a translation in x, z): a 2D rigid fit on the chin beads' (x, z). A 3D fit on
  // beads all on one side of the face leaves the roll and y badly determined. A misnamed bead
  // (several mm off) would tilt the fit: every pair of beads proposes a motion, the one most
  // beads agree with (within gate_mm) wins, and the fit is redone on its inliers.
  std::vector<Eigen::Vector2d> a, b;
  for (size_t k = 0; k < c.chin.size(); ++k)
    if (f.valid[c.chin[k]])
      a.push_back({c.x[k].x(), c.x[k].z()}), b.push_back({f.x[c.chin[k]].x(), f.x[c.chin[k]].z()});
  const int n = int(a.size());
  if (n < 3) return false;
  std::vector<int> all(n), best;
  for (int i = 0; i < n; ++i) all[i] = i;
  double best_cost = 1e18;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if ((a[i] - a[j]).norm() < 5) continue;  // too close to fix the rotation
      const Eigen::Matrix4d T = rigid_xz(a, b, {i, j});
      std::vector<int> in;
      double cost = 0;
      for (int k = 0; k < n; ++k) {
        const double e = err_xz(T, a[k], b[k]);
        if (e < c.gate_mm) in.push_back(k);
        cost += std::min(e, c.gate_mm);  // MSAC: inliers by residual, outliers by the gate
      }
      if (int(in.size()) > int(best.size()) || (in.size() == best.size() && cost < best_cost))
        best = in, best_cost = cost;
    }
  *frame_from_chart = rigid_xz(a, b, best.size() >= 3 ? best : all);
  return true;
}

bool predict_lt_from_chin(const JawChart& c, const PointSet& f, Eigen::Vector3d* lt) {
  Eigen::Matrix4d T;
  if (!jaw_from_chin(c, f, &T)) return false;
  *lt = T.topLeftCorner<3, 3>() * c.lt + T.topRightCorner<3, 1>();
  return true;
}

bool teeth_edge_px(const cv::Mat& bgr, double u, const LipMeasurement& lips,
                   const IncisorOptions& o, cv::Point2d* px) {
  if (!lips.open) return false;
  const int c = int(std::lround(u));
  const int lo = int(std::floor(lips.lower_inner_mid_px.y)),
            hi = int(std::ceil(lips.upper_inner_mid_px.y));
  if (c < 1 || c + 1 >= bgr.cols || lo >= bgr.rows || hi < 1 || lo - hi < 3) return false;
  // Scan up from the lower lip: the first tooth row within max_gap_px, then the run's top.
  int start = -1;
  for (int r = lo; r > hi && lo - r <= o.max_gap_px; --r)
    if (is_tooth(bgr.at<cv::Vec3b>(r, c), o)) {
      start = r;
      break;
    }
  if (start < 0) return false;
  int top = start;
  while (top - 1 > hi && is_tooth(bgr.at<cv::Vec3b>(top - 1, c), o)) --top;
  if (start - top + 1 < o.min_run_px) return false;
  // Sub-pixel: brightness crossing the threshold between rows top−1 and top (averaged over
  // three columns against texture noise).
  auto br = [&](int r) {
    double s = 0;
    for (int dc = -1; dc <= 1; ++dc) s += brightness(bgr.at<cv::Vec3b>(r, c + dc));
    return s / 3;
  };
  const double a = br(top - 1), b = br(top);
  const double f = b > a ? std::clamp((o.min_brightness - a) / (b - a), 0.0, 1.0) : 1.0;
  *px = cv::Point2d(u, top - 1 + f);
  return true;
}

bool measure_lt(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh,
                const LipMeasurement& lips, const Eigen::Vector3d& pred, const IncisorOptions& o,
                Eigen::Vector3d* lt) {
  if (!o.measure_teeth) return false;
  // The midline column: where the predicted LT projects, between the inner contours.
  const calib::Rig::Projection pr =
      rig.project(cfh.topLeftCorner<3, 3>() * pred + cfh.topRightCorner<3, 1>());
  if (!pr.direct_valid) return false;
  cv::Point2d px;
  if (!teeth_edge_px(bgr, pr.direct.x, lips, o, &px)) return false;
  Eigen::Vector3d org, dir;
  ray_in_head(rig, cfh, px, &org, &dir);
  if (std::abs(dir.x()) < 1e-6) return false;
  const Eigen::Vector3d x = org + dir * ((pred.x() - org.x()) / dir.x());
  // Another bright run (the upper teeth, a specular lip) lands far from the jaw's prediction.
  if ((x - pred).norm() > o.max_jump_mm) return false;
  *lt = x;
  return true;
}

LtCorrection fit_lt_correction(const std::vector<Eigen::Vector3d>& pred,
                               const std::vector<Eigen::Vector3d>& meas) {
  LtCorrection c;
  const int n = int(std::min(pred.size(), meas.size()));
  c.pairs = n;
  if (n == 0) return c;
  if (n < 8) {
    for (int i = 0; i < n; ++i) c.b += meas[i] - pred[i];
    c.b /= n;
    return c;
  }
  // Ridge toward the identity: measured − predicted regressed on [predicted − mean, 1].
  Eigen::Vector3d mp = Eigen::Vector3d::Zero(), mm = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) mp += pred[i], mm += meas[i];
  mp /= n, mm /= n;
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity() * 1.0, C = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d dp = pred[i] - mp, dr = (meas[i] - pred[i]) - (mm - mp);
    S += dp * dp.transpose(), C += dr * dp.transpose();
  }
  const Eigen::Matrix3d D = C * S.inverse();  // residual slope
  c.A = Eigen::Matrix3d::Identity() + D;
  c.b = mm - c.A * mp;
  return c;
}

}  // namespace mother::model
