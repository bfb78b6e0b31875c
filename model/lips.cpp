#include "model/lips.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "model/lips_internal.hpp"

namespace mother::model {

namespace detail {

// Bilinear blueness at a sub-pixel position (−1 outside the image).
double blueness_at(const cv::Mat& bgr, cv::Point2d p) {
  const int x0 = int(std::floor(p.x)), y0 = int(std::floor(p.y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= bgr.cols || y0 + 1 >= bgr.rows) return -1;
  const double fx = p.x - x0, fy = p.y - y0;
  auto b = [&](int x, int y) { return blueness(bgr.at<cv::Vec3b>(y, x)); };
  return (1 - fy) * ((1 - fx) * b(x0, y0) + fx * b(x0 + 1, y0)) +
         fy * ((1 - fx) * b(x0, y0 + 1) + fx * b(x0 + 1, y0 + 1));
}

// Sub-sample position where a profile crosses the 50 % level between the lip and its outside,
// near a run edge at sample k (rising: the run starts at k; else it ends at k). Profiles run
// from sample 0 outward-in; the result is a fractional sample index.
double crossing(const std::vector<double>& b, int k, bool rising, int window) {
  const int n = int(b.size());
  const int in0 = rising ? k : std::max(0, k - window),
            in1 = rising ? std::min(n - 1, k + window) : k;
  const int out0 = rising ? std::max(0, k - window) : k,
            out1 = rising ? k : std::min(n - 1, k + window);
  double lip = -1e9, out = 1e9;
  for (int i = in0; i <= in1; ++i) lip = std::max(lip, b[i]);
  for (int i = out0; i <= out1; ++i) out = std::min(out, b[i]);
  const double level = 0.5 * (lip + out);
  if (rising) {
    for (int i = std::max(1, out0); i <= in1; ++i)
      if (b[i] >= level)
        return i - 1 + std::clamp((level - b[i - 1]) / (b[i] - b[i - 1]), 0.0, 1.0);
    return k;
  }
  for (int i = std::min(n - 2, out1); i >= in0; --i)
    if (b[i] >= level) return i + std::clamp((b[i] - level) / (b[i] - b[i + 1]), 0.0, 1.0);
  return k;
}

}  // namespace detail

namespace {

using detail::blueness_at;
using detail::crossing;

bool fail(std::string* why, const std::string& m) {
  if (why) *why = m;
  return false;
}

// Bilinear brightness r + g + b (for the dark contact line of closed lips).
double brightness_at(const cv::Mat& bgr, cv::Point2d p) {
  const int x0 = int(std::floor(p.x)), y0 = int(std::floor(p.y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= bgr.cols || y0 + 1 >= bgr.rows) return 0;
  const double fx = p.x - x0, fy = p.y - y0;
  auto b = [&](int x, int y) {
    const cv::Vec3b& v = bgr.at<cv::Vec3b>(y, x);
    return double(v[0]) + v[1] + v[2];
  };
  return (1 - fy) * ((1 - fx) * b(x0, y0) + fx * b(x0 + 1, y0)) +
         fy * ((1 - fx) * b(x0, y0 + 1) + fx * b(x0 + 1, y0 + 1));
}

Eigen::Vector3d on_plane_x(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double x) {
  return o + d * ((x - o.x()) / d.x());
}

// The front of the blue profile in the mirror view over [z0, z1] in the mid-sagittal plane:
// the most anterior x where the lip begins, scanning from x_front backward.
bool mirror_front(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh, double z0,
                  double z1, double x_front, double x_back, const LipOptions& o, double* out) {
  const int nx = int((x_front - x_back) / o.step_mm) + 1;
  const int win = std::max(2, int(std::lround(o.edge_window_mm / o.step_mm)));
  std::vector<double> fronts;
  std::vector<double> b(nx);
  for (double z = z0; z <= z1; z += 0.25) {
    int first = -1;
    for (int k = 0; k < nx; ++k) {
      const calib::Rig::Projection pr =
          rig.project(apply_transform(cfh, Eigen::Vector3d(x_front - k * o.step_mm, 0, z)));
      b[k] = pr.mirror_valid ? blueness_at(bgr, pr.mirror) : -1;
      if (first < 0 && b[k] > o.min_blueness) first = k;
      if (first >= 0 && k > first + win) {
        for (int r = k + 1; r < nx; ++r) b[r] = b[k];
        break;
      }
    }
    if (first <= 0) {
      fronts.push_back(-1e9);
      continue;
    }
    fronts.push_back(x_front - crossing(b, first, true, win) * o.step_mm);
  }
  // Smoothed over three rows (noise), then the most anterior.
  double best = -1e9;
  for (size_t i = 1; i + 1 < fronts.size(); ++i)
    if (fronts[i - 1] > -1e8 && fronts[i] > -1e8 && fronts[i + 1] > -1e8)
      best = std::max(best, (fronts[i - 1] + fronts[i] + fronts[i + 1]) / 3);
  if (best < -1e8) return false;
  *out = best;
  return true;
}

// The extreme blue columns of the direct view round the chart's projected lips.
bool find_corners(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh,
                  const LipChart& chart, const LipOptions& o, std::array<cv::Point2d, 2>* out,
                  std::string* why) {
  std::array<cv::Point2d, kLipPoints> prior;
  for (int i = 0; i < kLipPoints; ++i) {
    const calib::Rig::Projection pr = rig.project(apply_transform(cfh, chart[i]));
    if (!pr.direct_valid) return fail(why, "chart lips outside the direct view");
    prior[i] = pr.direct;
  }
  const capture::PixelRect& dv = rig.split.direct;
  double u_lo = 1e9, u_hi = -1e9, v_lo = 1e9, v_hi = -1e9;
  for (const auto& p : prior)
    u_lo = std::min(u_lo, p.x), u_hi = std::max(u_hi, p.x), v_lo = std::min(v_lo, p.y),
    v_hi = std::max(v_hi, p.y);
  const int c0 = std::max(dv.x + 1, int(u_lo) - o.margin_px),
            c1 = std::min(dv.x + dv.w - 2, int(u_hi) + o.margin_px),
            r0 = std::max(dv.y + 1, int(v_lo) - o.margin_px),
            r1 = std::min(dv.y + dv.h - 2, int(v_hi) + o.margin_px);
  if (c1 - c0 < 8 || r1 - r0 < 8) return fail(why, "lip window too small");
  cv::Mat B(r1 - r0 + 1, c1 - c0 + 1, CV_64F);
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) B.at<double>(r - r0, c - c0) = blueness(bgr.at<cv::Vec3b>(r, c));
  const double thr = o.min_blueness;
  // A column counts when it holds a lip run of at least two rows (isolated noisy pixels do not).
  auto lip_column = [&](int c) {
    for (int r = 0; r + 1 < B.rows; ++r)
      if (B.at<double>(r, c) > thr && B.at<double>(r + 1, c) > thr) return true;
    return false;
  };
  int cmin = -1, cmax = -1;
  for (int c = 0; c < B.cols; ++c)
    if (lip_column(c)) {
      if (cmin < 0) cmin = c;
      cmax = c;
    }
  if (cmin < 0 || cmax - cmin < 6) return fail(why, "no blue lips in the direct view");
  auto corner = [&](int c, int outward) {
    double sr = 0, n = 0;
    for (int r = 0; r < B.rows; ++r)
      if (B.at<double>(r, c) > thr) sr += r, n += 1;
    const int r = int(std::lround(sr / n));
    const double bi = B.at<double>(r, c), bo = B.at<double>(r, c + outward);
    const double f = bo < thr && bi > bo ? (bi - thr) / (bi - bo) : 0;
    return cv::Point2d(c0 + c + outward * f, r0 + sr / n);
  };
  const cv::Point2d lo = corner(cmin, -1), hi = corner(cmax, +1);
  const bool l01_low = prior[0].x < prior[1].x;
  (*out)[0] = l01_low ? lo : hi, (*out)[1] = l01_low ? hi : lo;
  return true;
}

// The contours of the two lips in one frame, given the current depths and lateral positions.
struct Frame {
  const cv::Mat& bgr;
  const calib::Rig& rig;
  const Eigen::Matrix4d& cfh;
  const LipChart& chart;
  const LipOptions& o;
  double z_top = 0, z_bottom = 0;
};

// Corners at the given depths → y_seen, z_seen, width; the midline slit and the protrusions at
// the given L17 position.
bool measure_features(const Frame& f, const std::array<double, 2>& corner_x,
                      const Eigen::Vector2d& l17_xy, LipFeatures* ft, std::string* why) {
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector3d org, dir;
    ray_in_head(f.rig, f.cfh, ft->corner_px[c], &org, &dir);
    if (std::abs(dir.x()) < 1e-6) return fail(why, "corner ray parallel to the face");
    const Eigen::Vector3d p = on_plane_x(org, dir, corner_x[c]);
    ft->y_seen[c] = p.y(), ft->z_seen[c] = p.z();
  }
  ft->width = ft->y_seen[1] - ft->y_seen[0];
  LipContours mid;
  if (!contours_at(f.bgr, f.rig, f.cfh, l17_xy.x(), l17_xy.y(), f.z_top, f.z_bottom, f.o, &mid))
    return fail(why, "no lips at the midline of the direct view");
  ft->z_slit = 0.5 * (mid.upper_inner + mid.lower_inner);
  const double s = f.o.max_shift_mm;
  if (!mirror_front(f.bgr, f.rig, f.cfh, ft->z_slit, ft->z_slit + 14, f.chart[25].x() + s,
                    f.chart[25].x() - s, f.o, &ft->p_up) ||
      !mirror_front(f.bgr, f.rig, f.cfh, ft->z_slit - 16, ft->z_slit, f.chart[28].x() + s,
                    f.chart[28].x() - s, f.o, &ft->p_lo))
    return fail(why, "lip profile not found in the mirror view");
  return true;
}

// The frame's parameters against the chart, less what they read at the chart posture itself
// (the speaker's bias, lips.hpp): ΔP_up, ΔP_lo, ΔW, and 1.
Eigen::Vector4d deltas(const LipFeatures& ft, const LipChart& chart, const LipBias& bias) {
  const Eigen::Vector3d raw = chart_feature_bias(ft, chart);
  return {raw[0] - bias[0], raw[1] - bias[1], raw[2] - bias[2], 1.0};
}

double depth_of(const LipModel& m, const LipChart& chart, int i, const Eigen::Vector4d& d) {
  const auto& c = m.depth[i];
  return chart[i].x() + c[0] * d[0] + c[1] * d[1] + c[2] * d[2] + c[3];
}

// Which contours a point reads: 0 outer, 1 inner, 2 between (anterior), 3 corner.
int kind(int i) { return i < 2 ? 3 : i < 14 ? 0 : i < 24 ? 1 : 2; }

void pick(const LipContours& c, bool lower, double* outer, double* inner) {
  *outer = lower ? c.lower_outer : c.upper_outer;
  *inner = lower ? c.lower_inner : c.upper_inner;
}

Frame make_frame(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh,
                 const LipChart& chart, const LipOptions& o) {
  Frame f{bgr, rig, cfh, chart, o};
  double hi = -1e9, lo = 1e9;
  for (const auto& p : chart) hi = std::max(hi, p.z()), lo = std::min(lo, p.z());
  f.z_top = hi + o.search_mm, f.z_bottom = lo - o.search_mm;
  return f;
}

}  // namespace

bool LipOptions::check(std::string* why) const {
  if (!(min_blueness > 0 && min_blueness < 1)) return fail(why, "min_blueness must be in (0, 1)");
  if (margin_px < 2 || margin_px > 100) return fail(why, "margin_px must be in 2..100");
  if (!(step_mm > 0.01 && step_mm <= 1)) return fail(why, "step_mm must be in (0.01, 1]");
  if (!(search_mm > 0) || !(min_run_mm > 0) || !(edge_window_mm > 0))
    return fail(why, "search_mm, min_run_mm and edge_window_mm must be > 0");
  if (!(max_shift_mm > 0)) return fail(why, "max_shift_mm must be > 0");
  if (iterations < 1 || iterations > 10) return fail(why, "iterations must be in 1..10");
  if (!(band_mm >= 0 && band_mm <= 3)) return fail(why, "band_mm must be in [0, 3]");
  if (!(mirror_gate_mm > 0 && mirror_gate_mm <= 20))
    return fail(why, "mirror_gate_mm must be in (0, 20]");
  if (!(mirror_max_slide_mm > 0)) return fail(why, "mirror_max_slide_mm must be > 0");
  return true;
}

bool lip_chart_from(const PointSet& chart, LipChart* out) {
  for (int i = 0; i < kLipPoints; ++i) {
    if (!chart.valid[kFirstLip + i]) return false;
    (*out)[i] = chart.x[kFirstLip + i];
  }
  return true;
}

bool lip_is_upper(int i) {
  return (i >= 2 && i <= 8) || (i >= 14 && i <= 18) || (i >= 24 && i <= 26);
}
bool lip_is_lower(int i) { return (i >= 9 && i <= 13) || (i >= 19 && i <= 23) || i >= 27; }

double blueness(const cv::Vec3b& p) {
  const double b = p[0], g = p[1], r = p[2];
  return (b - std::max(r, g)) / (r + g + b + 1);
}

void ray_in_head(const calib::Rig& rig, const Eigen::Matrix4d& cfh, cv::Point2d px,
                 Eigen::Vector3d* origin, Eigen::Vector3d* direction) {
  const cv::Point2d n = rig.undistort(px);
  const Eigen::Matrix3d R = cfh.topLeftCorner<3, 3>().transpose();  // head_from_camera
  *origin = -R * cfh.topRightCorner<3, 1>();
  *direction = (R * Eigen::Vector3d(n.x, n.y, 1)).normalized();
}

bool contours_at(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh, double x,
                 double y, double z_top, double z_bottom, const LipOptions& o, LipContours* out) {
  const int n = int((z_top - z_bottom) / o.step_mm) + 1;
  if (n < 8) return false;
  std::vector<double> b(n), lum(n);
  std::vector<cv::Point2d> px(n);
  for (int k = 0; k < n; ++k) {
    const calib::Rig::Projection pr =
        rig.project(apply_transform(cfh, Eigen::Vector3d(x, y, z_top - k * o.step_mm)));
    if (!pr.direct_valid) return false;
    px[k] = pr.direct, b[k] = blueness_at(bgr, pr.direct);
    if (o.band_mm > 0) {  // the band's mean: MJPEG noise averaged along the contour
      const double z = z_top - k * o.step_mm;
      for (double dy : {-o.band_mm, o.band_mm}) {
        const calib::Rig::Projection q =
            rig.project(apply_transform(cfh, Eigen::Vector3d(x, y + dy, z)));
        b[k] += q.direct_valid ? blueness_at(bgr, q.direct) : b[k] / 3;
      }
      b[k] /= 3;
    }
  }
  // Lip runs (above the threshold, at least min_run_mm long).
  const int min_run = std::max(2, int(std::lround(o.min_run_mm / o.step_mm)));
  std::vector<std::pair<int, int>> runs;
  for (int k = 0; k < n; ++k) {
    if (b[k] <= o.min_blueness) continue;
    int e = k;
    while (e + 1 < n && b[e + 1] > o.min_blueness) ++e;
    if (e - k + 1 >= min_run) runs.push_back({k, e});
    k = e;
  }
  if (runs.empty() || runs.front().first == 0 || runs.back().second == n - 1) return false;
  const int win = std::max(2, int(std::lround(o.edge_window_mm / o.step_mm)));
  auto z_of = [&](double k) { return z_top - k * o.step_mm; };
  out->upper_outer = z_of(crossing(b, runs.front().first, true, win));
  out->lower_outer = z_of(crossing(b, runs.back().second, false, win));
  // The mouth: the widest gap between runs (a highlight splits a lip by a narrower one).
  int gap = -1, best = 0;
  for (size_t r = 1; r < runs.size(); ++r)
    if (runs[r].first - runs[r - 1].second > best)
      best = runs[r].first - runs[r - 1].second, gap = int(r);
  if (gap > 0 && best * o.step_mm >= 0.3) {
    out->open = true;
    out->upper_inner = z_of(crossing(b, runs[gap - 1].second, false, win));
    out->lower_inner = z_of(crossing(b, runs[gap].first, true, win));
    return true;
  }
  // Closed lips: the contact line is the darkest row of the middle of the run.
  out->open = false;
  const int a = runs.front().first, e = runs.back().second, len = e - a;
  const int s0 = a + int(0.2 * len), s1 = a + int(0.8 * len);
  int kmin = -1;
  double vmin = 1e18;
  for (int k = s0; k <= s1; ++k) {
    const double v = brightness_at(bgr, px[k]);
    lum[k] = v;
    if (v < vmin) vmin = v, kmin = k;
  }
  if (kmin < 0) return false;
  double sub = kmin;
  if (kmin > s0 && kmin < s1) {
    const double ym = lum[kmin - 1], y0 = lum[kmin], yp = lum[kmin + 1], den = ym - 2 * y0 + yp;
    if (den > 1e-9) sub += std::clamp(0.5 * (ym - yp) / den, -0.5, 0.5);
  }
  out->upper_inner = out->lower_inner = z_of(sub);
  return true;
}

Eigen::Vector3d chart_feature_bias(const LipFeatures& ft, const LipChart& chart) {
  return {ft.p_up - chart[25].x(), ft.p_lo - chart[28].x(),
          ft.width - (chart[1].y() - chart[0].y())};
}

LipBias lip_feature_bias(const std::vector<LipTrainingFrame>& frames) {
  LipBias sum = LipBias::Zero();
  for (const LipTrainingFrame& t : frames)
    sum += chart_feature_bias(t.features, t.truth);  // measured − the true lips' own
  return frames.empty() ? sum : LipBias(sum / double(frames.size()));
}

bool fit_lips(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh,
              const LipChart& chart, const LipBias& bias, const LipOptions& o, LipMeasurement* out,
              std::string* why) {
  return fit_lips(bgr, rig, cfh, chart, bias, LipModel::generic(), o, out, why);
}

bool fit_lips(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh,
              const LipChart& chart, const LipBias& bias, const LipModel& model,
              const LipOptions& o, LipMeasurement* out, std::string* why) {
  if (!o.check(why)) return false;
  const Frame f = make_frame(bgr, rig, cfh, chart, o);
  LipMeasurement m;
  LipFeatures& ft = m.features;
  if (!find_corners(bgr, rig, cfh, chart, o, &ft.corner_px, why)) return false;
  Eigen::Vector4d d(0, 0, 0, 1);
  std::array<double, kLipPoints> xs{}, ys{};
  auto place = [&]() {
    for (int i = 0; i < kLipPoints; ++i) xs[i] = depth_of(model, chart, i, d);
    for (int c = 0; c < 2; ++c)
      ys[c] = ft.y_seen[c] + model.lateral[c][0] + model.lateral[c][1] * d[2];
    for (int i = 2; i < kLipPoints; ++i)
      ys[i] = ys[0] + (model.lateral[i][0] + model.lateral[i][1] * d[2]) * (ys[1] - ys[0]);
  };
  for (int c = 0; c < 2; ++c) ft.y_seen[c] = chart[c].y();
  place();
  for (int it = 0; it < o.iterations; ++it) {
    if (!measure_features(f, {xs[0], xs[1]}, {xs[16], ys[16]}, &ft, why)) return false;
    d = deltas(ft, chart, bias);
    place();
  }
  for (int i = 0; i < kLipPoints; ++i) {
    double z;
    const auto& h = model.height[i];
    const double dp = lip_is_lower(i) ? d[1] : lip_is_upper(i) ? d[0] : 0.5 * (d[0] + d[1]);
    const double offset = h[1] + h[2] * dp + h[3] * d[2];
    if (kind(i) == 3) {
      z = ft.z_seen[i] + offset;
    } else {
      LipContours c;
      if (!contours_at(bgr, rig, cfh, xs[i], ys[i], f.z_top, f.z_bottom, o, &c))
        return fail(why, "lip contour not found at " + point_names()[kFirstLip + i]);
      double zo, zi;
      pick(c, lip_is_lower(i), &zo, &zi);
      z = zo + h[0] * (zi - zo) + offset;
    }
    m.x[i] = {xs[i], ys[i], z};
    const calib::Rig::Projection pr = rig.project(apply_transform(cfh, m.x[i]));
    m.direct_px[i] = pr.direct;
  }
  m.shift_upper_mm = d[0], m.shift_lower_mm = d[1];
  m.upper_inner_mid_px = m.direct_px[16];  // L17
  m.lower_inner_mid_px = m.direct_px[21];  // L22
  LipContours mid;
  m.open = contours_at(bgr, rig, cfh, xs[16], ys[16], f.z_top, f.z_bottom, o, &mid) && mid.open &&
           m.direct_px[21].y - m.direct_px[16].y > 1.5;
  *out = m;
  return true;
}

bool observe_lip_training(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh,
                          const LipChart& chart, const LipChart& truth, const LipOptions& o,
                          LipTrainingFrame* out, std::string* why) {
  if (!o.check(why)) return false;
  const Frame f = make_frame(bgr, rig, cfh, chart, o);
  LipTrainingFrame t;
  t.chart = chart, t.truth = truth;
  if (!find_corners(bgr, rig, cfh, chart, o, &t.features.corner_px, why)) return false;
  if (!measure_features(f, {truth[0].x(), truth[1].x()}, {truth[16].x(), truth[16].y()},
                        &t.features, why))
    return false;
  for (int i = 2; i < kLipPoints; ++i)
    t.seen[i] =
        contours_at(bgr, rig, cfh, truth[i].x(), truth[i].y(), f.z_top, f.z_bottom, o, &t.at[i]);
  t.seen[0] = t.seen[1] = true;
  for (int i = 0; i < kLipPoints; ++i) {
    double x;
    t.mirror_x[size_t(i)] = mirror_contour_depth(bgr, rig, cfh, truth[i].y(), truth[i].z(),
                                                 truth[i].x(), LipModel::mirror_edge(i), o, &x)
                                ? x
                                : std::nan("");
  }
  *out = t;
  return true;
}

bool learn_lip_model(const std::vector<LipTrainingFrame>& frames, LipModel* out, std::string* why) {
  if (frames.size() < 8) return fail(why, "a lip model needs at least 8 training frames");
  LipModel m;
  m.frames = int(frames.size());
  auto solve = [](const Eigen::MatrixXd& A, const Eigen::VectorXd& y) {
    // Light ridge: a parameter that does not vary in the reference stays at 0.
    Eigen::MatrixXd N = A.transpose() * A;
    for (int k = 0; k + 1 < N.cols(); ++k) N(k, k) += 1e-3 * A.rows();
    return Eigen::VectorXd(N.ldlt().solve(A.transpose() * y));
  };
  for (int i = 0; i < kLipPoints; ++i) {
    const bool up = lip_is_upper(i), lo = lip_is_lower(i);
    std::vector<int> cols = up   ? std::vector<int>{0, 2, 3}
                            : lo ? std::vector<int>{1, 2, 3}
                                 : std::vector<int>{0, 1, 2, 3};
    std::vector<const LipTrainingFrame*> use;
    for (const auto& t : frames)
      if (t.seen[i]) use.push_back(&t);
    if (use.size() < 8) return fail(why, "too few frames see " + point_names()[kFirstLip + i]);
    const int n = int(use.size());
    Eigen::MatrixXd A(n, cols.size()), L(n, 2);
    Eigen::VectorXd yx(n), yy(n), zo(n), zi(n), zt(n);
    for (int r = 0; r < n; ++r) {
      const LipTrainingFrame& t = *use[r];
      const Eigen::Vector4d d = deltas(t.features, t.chart, t.bias);
      for (size_t k = 0; k < cols.size(); ++k) A(r, k) = d[cols[k]];
      yx[r] = t.truth[i].x() - t.chart[i].x();
      L(r, 0) = 1, L(r, 1) = d[2];
      if (i < 2) {
        yy[r] = t.truth[i].y() - t.features.y_seen[i];
        zo[r] = zi[r] = t.features.z_seen[i];
      } else {
        yy[r] = (t.truth[i].y() - t.truth[0].y()) / (t.truth[1].y() - t.truth[0].y());
        pick(t.at[i], lo, &zo[r], &zi[r]);
      }
      zt[r] = t.truth[i].z();
    }
    const Eigen::VectorXd cx = solve(A, yx), cl = L.colPivHouseholderQr().solve(yy);
    for (size_t k = 0; k < cols.size(); ++k) m.depth[i][cols[k]] = cx[k];
    m.lateral[i] = {cl[0], cl[1]};
    // Height: [share (anterior lines only), 1, ΔP of the point's lip, ΔW].
    const bool free_share = kind(i) == 2;
    const double share = kind(i) == 1 ? 1.0 : 0.0;
    Eigen::MatrixXd H(n, free_share ? 4 : 3);
    for (int r = 0; r < n; ++r) {
      const Eigen::Vector4d d = deltas(use[r]->features, use[r]->chart, use[r]->bias);
      const double dp = lo ? d[1] : up ? d[0] : 0.5 * (d[0] + d[1]);
      int k = 0;
      if (free_share) H(r, k++) = zi[r] - zo[r];
      H(r, k++) = 1, H(r, k++) = dp, H(r, k++) = d[2];
    }
    const Eigen::VectorXd target = zt - zo - share * (zi - zo);
    const Eigen::VectorXd ch = H.colPivHouseholderQr().solve(target);
    m.height[i] = free_share ? std::array<double, 4>{ch[0], ch[1], ch[2], ch[3]}
                             : std::array<double, 4>{share, ch[0], ch[1], ch[2]};
    if (LipModel::uses_mirror_depth(i)) {  // the mirror depth's offset: true − seen, the mean
      double sum = 0;
      int k = 0;
      for (const LipTrainingFrame* t : use)
        if (std::isfinite(t->mirror_x[size_t(i)]))
          sum += t->truth[i].x() - t->mirror_x[size_t(i)], ++k;
      if (k < 8)
        return fail(why, "too few frames see " + point_names()[kFirstLip + i] + " in the mirror");
      m.mirror_dx[size_t(i)] = sum / k;
    }
  }
  *out = m;
  return true;
}

}  // namespace mother::model
