#include "model/lips.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

namespace mother::model {
namespace {

Eigen::Vector3d apply(const Eigen::Matrix4d& T, const Eigen::Vector3d& x) {
  return T.topLeftCorner<3, 3>() * x + T.topRightCorner<3, 1>();
}

bool fail(std::string* why, const std::string& m) {
  if (why) *why = m;
  return false;
}

// Least-squares polynomial v(u) with one outlier-rejection round; evaluated by eval().
struct Poly {
  Eigen::VectorXd c;
  double u0 = 0, hw = 1;
  double eval(double u) const {
    const double t = (u - u0) / hw;
    double v = 0, p = 1;
    for (int k = 0; k < c.size(); ++k) v += c[k] * p, p *= t;
    return v;
  }
};

bool fit_poly(const std::vector<cv::Point2d>& pts, int degree, Poly* out) {
  if (pts.size() < 3) return false;
  double lo = pts.front().x, hi = pts.front().x;
  for (const auto& p : pts) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
  out->u0 = 0.5 * (lo + hi), out->hw = std::max(1.0, 0.5 * (hi - lo));
  const int deg = std::min<int>(degree, int(pts.size()) / 3);
  std::vector<bool> use(pts.size(), true);
  for (int round = 0; round < 2; ++round) {
    int n = 0;
    for (bool u : use) n += u;
    if (n < deg + 1) return false;
    Eigen::MatrixXd A(n, deg + 1);
    Eigen::VectorXd b(n);
    int r = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!use[i]) continue;
      const double t = (pts[i].x - out->u0) / out->hw;
      double p = 1;
      for (int k = 0; k <= deg; ++k) A(r, k) = p, p *= t;
      b[r++] = pts[i].y;
    }
    out->c = A.colPivHouseholderQr().solve(b);
    std::vector<double> res;
    for (size_t i = 0; i < pts.size(); ++i) res.push_back(std::abs(out->eval(pts[i].x) - pts[i].y));
    std::vector<double> sorted = res;
    std::sort(sorted.begin(), sorted.end());
    const double gate = std::max(1.0, 3 * sorted[sorted.size() / 2]);
    for (size_t i = 0; i < pts.size(); ++i) use[i] = res[i] <= gate;
  }
  return true;
}

// Bilinear blueness at a sub-pixel position (−1 outside the image).
double blueness_at(const cv::Mat& bgr, cv::Point2d p) {
  const int x0 = int(std::floor(p.x)), y0 = int(std::floor(p.y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= bgr.cols || y0 + 1 >= bgr.rows) return -1;
  const double fx = p.x - x0, fy = p.y - y0;
  auto b = [&](int x, int y) { return blueness(bgr.at<cv::Vec3b>(y, x)); };
  return (1 - fy) * ((1 - fx) * b(x0, y0) + fx * b(x0 + 1, y0)) +
         fy * ((1 - fx) * b(x0, y0 + 1) + fx * b(x0 + 1, y0 + 1));
}

Eigen::Vector3d on_plane_x(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double x) {
  return o + d * ((x - o.x()) / d.x());
}

}  // namespace

bool LipOptions::check(std::string* why) const {
  if (!(min_blueness > 0 && min_blueness < 1)) return fail(why, "min_blueness must be in (0, 1)");
  if (margin_px < 2 || margin_px > 100) return fail(why, "margin_px must be in 2..100");
  if (min_run_px < 1) return fail(why, "min_run_px must be ≥ 1");
  if (poly_degree < 1 || poly_degree > 6) return fail(why, "poly_degree must be in 1..6");
  if (!(max_shift_mm > 0) || !(shift_step_mm > 0) || shift_step_mm > max_shift_mm)
    return fail(why, "need 0 < shift_step_mm ≤ max_shift_mm");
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

bool fit_lips(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& cfh,
              const LipChart& chart, const LipOptions& o, LipMeasurement* out, std::string* why) {
  if (!o.check(why)) return false;
  std::array<cv::Point2d, kLipPoints> prior;
  for (int i = 0; i < kLipPoints; ++i) {
    const calib::Rig::Projection pr = rig.project(apply(cfh, chart[i]));
    if (!pr.direct_valid) return fail(why, "chart lips outside the direct view");
    prior[i] = pr.direct;
  }
  // Search window: the chart's lips plus a margin, inside the direct view.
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
  // Corners: the extreme blue columns (sub-pixel along the corner's row).
  int cmin = -1, cmax = -1;
  for (int c = 0; c < B.cols; ++c)
    for (int r = 0; r < B.rows; ++r)
      if (B.at<double>(r, c) > thr) {
        if (cmin < 0) cmin = c;
        cmax = c;
        break;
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
  const cv::Point2d lo_corner = corner(cmin, -1), hi_corner = corner(cmax, +1);
  const bool l01_low = prior[0].x < prior[1].x;
  const cv::Point2d cR = l01_low ? lo_corner : hi_corner, cL = l01_low ? hi_corner : lo_corner;
  // Column scans: the four contours.
  std::vector<cv::Point2d> up_out, up_in, lo_in, lo_out;
  auto edge_top = [&](int c, int r) {  // crossing between rows r−1 (below thr) and r
    const double a = B.at<double>(r - 1, c), b = B.at<double>(r, c);
    return r - 1 + (b > a ? std::clamp((thr - a) / (b - a), 0.0, 1.0) : 1.0);
  };
  auto edge_bottom = [&](int c, int r) {  // crossing between rows r and r+1 (below thr)
    const double a = B.at<double>(r, c), b = B.at<double>(r + 1, c);
    return r + (a > b ? std::clamp((a - thr) / (a - b), 0.0, 1.0) : 0.0);
  };
  const int mid_col = int(std::lround(0.5 * (cmin + cmax)));
  bool open_mid = false;
  for (int c = cmin + 1; c < cmax; ++c) {
    std::vector<std::pair<int, int>> runs;
    for (int r = 1; r + 1 < B.rows; ++r) {
      if (B.at<double>(r, c) <= thr) continue;
      int e = r;
      while (e + 2 < B.rows && B.at<double>(e + 1, c) > thr) ++e;
      if (e - r + 1 >= o.min_run_px) runs.push_back({r, e});
      r = e;
    }
    if (runs.empty()) continue;
    const double u = c0 + c;
    const auto& top = runs.front();
    const auto& bot = runs.back();
    up_out.push_back({u, r0 + edge_top(c, top.first)});
    lo_out.push_back({u, r0 + edge_bottom(c, bot.second)});
    double ui, li;
    if (runs.size() >= 2) {
      ui = edge_bottom(c, top.second), li = edge_top(c, bot.first);
    } else {
      // Closed lips: the contact line is the least blue row inside the run (the slit's shade).
      int best = -1;
      double bv = 1e9;
      const int a = top.first + 1, e = top.second - 1;
      for (int r = a; r <= e; ++r)
        if (B.at<double>(r, c) < bv) bv = B.at<double>(r, c), best = r;
      if (best < 0) continue;
      double sub = best;
      if (best > a && best < e) {
        const double ym = B.at<double>(best - 1, c), y0 = B.at<double>(best, c),
                     yp = B.at<double>(best + 1, c), den = ym - 2 * y0 + yp;
        if (den > 1e-9) sub += std::clamp(0.5 * (ym - yp) / den, -0.5, 0.5);
      }
      ui = li = sub;
    }
    up_in.push_back({u, r0 + ui});
    lo_in.push_back({u, r0 + li});
    if (c == mid_col) open_mid = runs.size() >= 2;
  }
  Poly p_uo, p_ui, p_li, p_lo;
  if (!fit_poly(up_out, o.poly_degree, &p_uo) || !fit_poly(up_in, o.poly_degree, &p_ui) ||
      !fit_poly(lo_in, o.poly_degree, &p_li) || !fit_poly(lo_out, o.poly_degree, &p_lo))
    return fail(why, "lip contours not found");
  // Each point's column, placed between the corners as the chart places it.
  const double span = prior[1].x - prior[0].x;
  if (std::abs(span) < 4) return fail(why, "chart lips degenerate in the direct view");
  auto col = [&](int i) { return cR.x + (cL.x - cR.x) * (prior[i].x - prior[0].x) / span; };
  LipMeasurement m;
  m.direct_px[0] = cR, m.direct_px[1] = cL;
  for (int i = 2; i <= 8; ++i) m.direct_px[i] = {col(i), p_uo.eval(col(i))};
  for (int i = 9; i <= 13; ++i) m.direct_px[i] = {col(i), p_lo.eval(col(i))};
  for (int i = 14; i <= 18; ++i) m.direct_px[i] = {col(i), p_ui.eval(col(i))};
  for (int i = 19; i <= 23; ++i) m.direct_px[i] = {col(i), p_li.eval(col(i))};
  // Anterior lines: at the chart's share of the lip height (midline points L06/L17/L26 and
  // L12/L22/L29 of the chart's projection).
  const double fu = std::clamp((prior[25].y - prior[5].y) / (prior[16].y - prior[5].y), 0.0, 1.0),
               fl = std::clamp((prior[28].y - prior[11].y) / (prior[21].y - prior[11].y), 0.0, 1.0);
  for (int i = 24; i <= 26; ++i) {
    const double u = col(i), a = p_uo.eval(u);
    m.direct_px[i] = {u, a + fu * (p_ui.eval(u) - a)};
  }
  for (int i = 27; i <= 29; ++i) {
    const double u = col(i), a = p_lo.eval(u);
    m.direct_px[i] = {u, a + fl * (p_li.eval(u) - a)};
  }
  // Protrusion: the midline anterior point's ray against the mirror view's front silhouette.
  auto shift_of = [&](int i, double* shift) {
    Eigen::Vector3d org, dir;
    ray_in_head(rig, cfh, m.direct_px[i], &org, &dir);
    double prev_b = -1, prev_s = 0;
    for (double s = o.max_shift_mm; s >= -o.max_shift_mm; s -= o.shift_step_mm) {
      const calib::Rig::Projection pr =
          rig.project(apply(cfh, on_plane_x(org, dir, chart[i].x() + s)));
      if (!pr.mirror_valid) continue;
      const double b = blueness_at(bgr, pr.mirror);
      if (b > thr) {
        *shift = prev_b < 0 ? s : s + o.shift_step_mm * (b - thr) / (b - prev_b);
        return prev_b >= 0 || s < o.max_shift_mm;
      }
      prev_b = b, prev_s = s;
    }
    (void)prev_s;
    return false;
  };
  if (!shift_of(25, &m.shift_upper_mm) || !shift_of(28, &m.shift_lower_mm))
    return fail(why, "lip profile not found in the mirror view");
  for (int i = 0; i < kLipPoints; ++i) {
    const bool upper = lip_is_upper(i), lower = lip_is_lower(i);
    const double s = upper   ? m.shift_upper_mm
                     : lower ? m.shift_lower_mm
                             : 0.5 * (m.shift_upper_mm + m.shift_lower_mm);
    Eigen::Vector3d org, dir;
    ray_in_head(rig, cfh, m.direct_px[i], &org, &dir);
    m.x[i] = on_plane_x(org, dir, chart[i].x() + s);
  }
  m.upper_inner_mid_px = m.direct_px[16];  // L17
  m.lower_inner_mid_px = m.direct_px[21];  // L22
  m.open = open_mid && m.direct_px[21].y - m.direct_px[16].y > 1.5;
  *out = m;
  return true;
}

}  // namespace mother::model
