#include "model/lip_shape.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace mother::model {

namespace {

bool fail(std::string* why, const std::string& m) {
  if (why) *why = m;
  return false;
}

double own_protrusion(int i, double p_up, double p_lo) {
  return lip_is_upper(i) ? p_up : lip_is_lower(i) ? p_lo : 0.5 * (p_up + p_lo);
}

}  // namespace

void lip_shape_features(const LipChart& l, double* p_up, double* p_lo, double* width,
                        double* z_slit) {
  *p_up = l[25].x(), *p_lo = l[28].x();
  *width = l[1].y() - l[0].y();
  *z_slit = 0.5 * (l[16].z() + l[21].z());
}

LipChart LipShape::place(double p_up, double p_lo, double w, double z_s) const {
  LipChart c;
  for (int i = 0; i < kLipPoints; ++i) {
    const auto& q = k[i];
    c[i] = Eigen::Vector3d(own_protrusion(i, p_up, p_lo) + q[0] + q[1] * w, q[2] + q[3] * w,
                           z_s + q[4] + q[5] * w);
  }
  return c;
}

Eigen::Vector3d LipShape::lt_from(const LipChart& l) const {
  return Eigen::Vector3d(l[28].x() + lt_offset[0], lt_offset[1], l[21].z() + lt_offset[2]);
}

bool learn_lip_shape(const std::vector<LipChart>& frames, const std::vector<Eigen::Vector3d>& lt,
                     LipShape* out, std::string* why) {
  const int n = int(frames.size());
  if (n < 8) return fail(why, "a lip shape needs at least 8 frames, got " + std::to_string(n));
  LipShape s;
  Eigen::MatrixXd A(n, 2);
  std::vector<double> pu(n), pl(n), w(n), zs(n);
  double sp = 0, sw = 0, sz = 0;
  for (int f = 0; f < n; ++f) {
    lip_shape_features(frames[f], &pu[f], &pl[f], &w[f], &zs[f]);
    A(f, 0) = 1, A(f, 1) = w[f];
    sp += pu[f], sw += w[f], sz += zs[f];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 2) return fail(why, "the training frames' mouth width does not vary");
  for (int i = 0; i < kLipPoints; ++i) {
    Eigen::VectorXd bx(n), by(n), bz(n);
    for (int f = 0; f < n; ++f) {
      const Eigen::Vector3d& x = frames[f][i];
      bx[f] = x.x() - own_protrusion(i, pu[f], pl[f]), by[f] = x.y(), bz[f] = x.z() - zs[f];
    }
    const Eigen::Vector2d cx = qr.solve(bx), cy = qr.solve(by), cz = qr.solve(bz);
    s.k[i] = {cx[0], cx[1], cy[0], cy[1], cz[0], cz[1]};
  }
  s.p_typical = sp / n, s.w_typical = sw / n, s.z_typical = sz / n;
  if (lt.size() == frames.size()) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (int f = 0; f < n; ++f)
      m += lt[size_t(f)] - Eigen::Vector3d(frames[f][28].x(), 0, frames[f][21].z());
    m /= n;
    s.lt_offset = {m.x(), m.y(), m.z()};
  }
  s.frames = n;
  *out = s;
  return true;
}

bool lip_chart_from_image(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh,
                          const LipShape& shape, const LipOptions& o, LipChart* out,
                          LipBias* bias_out, std::string* why, int rounds) {
  LipChart chart = shape.place(shape.p_typical, shape.p_typical, shape.w_typical, shape.z_typical);
  // The chart's bias: the features it was placed at, against its own points.
  LipFeatures placed;
  placed.p_up = placed.p_lo = shape.p_typical, placed.width = shape.w_typical;
  LipBias bias = chart_feature_bias(placed, chart);
  LipMeasurement m;
  std::string w;
  for (int r = 0; r < std::max(1, rounds); ++r) {
    if (!fit_lips(bgr, rig, cfh, chart, bias, o, &m, &w))
      return fail(why, "lip chart from the image, round " + std::to_string(r + 1) + ": " + w);
    const LipFeatures& f = m.features;
    LipChart next = shape.place(f.p_up, f.p_lo, f.width, f.z_slit);
    // Seen in the direct view: lateral positions and heights are the fit's own.
    for (int i = 0; i < kLipPoints; ++i) next[i].y() = m.x[i].y(), next[i].z() = m.x[i].z();
    double moved = 0;
    for (int i = 0; i < kLipPoints; ++i) moved = std::max(moved, (next[i] - chart[i]).norm());
    chart = next;
    bias = chart_feature_bias(f, chart);
    if (moved < 0.02) break;
  }
  *out = chart;
  if (bias_out) *bias_out = bias;
  return true;
}

}  // namespace mother::model
