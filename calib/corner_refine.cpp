#include "calib/corner_refine.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace mother::calib {

bool EdgeRefineOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(window_cells >= 0.2 && window_cells <= 0.9)) return bad("window_cells must be in 0.2..0.9");
  if (!(max_window_px >= 1 && max_window_px <= 6)) return bad("max_window_px must be in 1..6");
  if (!(end_margin >= 0.05 && end_margin <= 0.3)) return bad("end_margin must be in 0.05..0.3");
  if (!(max_shift_px >= 0.2 && max_shift_px <= 5)) return bad("max_shift_px must be in 0.2..5");
  if (!(min_contrast >= 0 && min_contrast <= 1)) return bad("min_contrast must be in 0..1");
  if (!(outlier_px >= 0.05 && outlier_px <= 2)) return bad("outlier_px must be in 0.05..2");
  if (!(min_cell_px >= 0.5 && min_cell_px <= 5)) return bad("min_cell_px must be in 0.5..5");
  return true;
}

cv::Mat linearize(const cv::Mat& gray8, double gamma) {
  CV_Assert(gray8.type() == CV_8UC1);
  float lut[256];
  for (int v = 0; v < 256; ++v) {
    const double e = v / 255.0;
    lut[v] = gamma > 0 ? float(std::pow(e, gamma))
                       : float(e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4));
  }
  cv::Mat out(gray8.size(), CV_32F);
  for (int y = 0; y < gray8.rows; ++y) {
    const uint8_t* s = gray8.ptr<uint8_t>(y);
    float* d = out.ptr<float>(y);
    for (int x = 0; x < gray8.cols; ++x) d[x] = lut[s[x]];
  }
  return out;
}

bool sample_bilinear(const cv::Mat& im, double x, double y, double* v) {
  if (!(x >= 0 && y >= 0 && x <= im.cols - 1 && y <= im.rows - 1)) return false;
  const int x0 = std::min(int(x), im.cols - 2), y0 = std::min(int(y), im.rows - 2);
  const double fx = x - x0, fy = y - y0;
  const float *r0 = im.ptr<float>(y0), *r1 = im.ptr<float>(y0 + 1);
  *v =
      (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  return true;
}

bool edge_offset(const cv::Mat& linear, const cv::Point2d& p, const cv::Point2d& n, double w,
                 double lo, double hi, double* offset, double* width) {
  // Area under the normalised profile over [e − w, e + w], twice (re-centred once).
  const double step = 0.1;
  double e = 0;
  for (int pass = 0; pass < 2; ++pass) {
    double area = 0, spread = 0;
    const int m = int(std::lround(2 * w / step));
    for (int j = 0; j <= m; ++j) {
      const double s = e - w + j * (2 * w / m);
      double v = 0;
      if (!sample_bilinear(linear, p.x + s * n.x, p.y + s * n.y, &v)) return false;
      const double f = std::clamp((v - lo) / (hi - lo), -0.5, 1.5);
      const double g = std::clamp(f, 0.0, 1.0);
      area += (j == 0 || j == m ? 0.5 : 1.0) * f * (2 * w / m);
      spread += (j == 0 || j == m ? 0.5 : 1.0) * 4 * g * (1 - g) * (2 * w / m);
    }
    e = e + w - area;
    if (std::abs(e) > w) return false;  // no step inside the window
    if (width) *width = spread;
  }
  *offset = e;
  return true;
}

namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Line {
  cv::Point2d p, d;  // a point on it, unit direction
};

// Total least squares line through `pts`; *rms = RMS orthogonal distance.
Line fit_line(const std::vector<cv::Point2d>& pts, double* rms) {
  cv::Point2d m(0, 0);
  for (const cv::Point2d& q : pts) m += q;
  m /= double(pts.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const cv::Point2d& q : pts) {
    const cv::Point2d r = q - m;
    sxx += r.x * r.x, sxy += r.x * r.y, syy += r.y * r.y;
  }
  // Direction: eigenvector of the larger eigenvalue of the scatter matrix.
  const double th = 0.5 * std::atan2(2 * sxy, sxx - syy);
  Line l{m, {std::cos(th), std::sin(th)}};
  double ss = 0;
  for (const cv::Point2d& q : pts) {
    const cv::Point2d r = q - m;
    const double e = r.x * -l.d.y + r.y * l.d.x;
    ss += e * e;
  }
  *rms = std::sqrt(ss / double(pts.size()));
  return l;
}

double distance(const Line& l, const cv::Point2d& q) {
  const cv::Point2d r = q - l.p;
  return std::abs(r.x * -l.d.y + r.y * l.d.x);
}

bool intersect(const Line& a, const Line& b, cv::Point2d* x) {
  const double den = a.d.x * b.d.y - a.d.y * b.d.x;  // sin of the angle between them
  if (std::abs(den) < 0.2) return false;             // nearly parallel: not a tag's corner
  const cv::Point2d r = b.p - a.p;
  const double t = (r.x * b.d.y - r.y * b.d.x) / den;
  *x = a.p + t * a.d;
  return true;
}

}  // namespace

bool refine_tag_corners(const cv::Mat& linear, const EdgeRefineOptions& o,
                        std::array<cv::Point2f, 4>* corners, EdgeRefineStats* stats,
                        const EdgeLens* lens) {
  EdgeRefineStats local;
  EdgeRefineStats& st = stats ? *stats : local;
  st = {};
  auto fail = [&](const char* why) {
    st.why_not = why;
    return false;
  };
  CV_Assert(linear.type() == CV_32FC1);
  std::array<cv::Point2d, 4> c;
  cv::Point2d centre(0, 0);
  for (int k = 0; k < 4; ++k) {
    c[k] = (*corners)[k];
    centre += c[k] / 4;
  }
  double len[4];
  for (int k = 0; k < 4; ++k) len[k] = cv::norm(c[(k + 1) % 4] - c[k]);
  std::array<Line, 4> lines;
  double ss = 0;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d a = c[k], b = c[(k + 1) % 4];
    const cv::Point2d d = (b - a) / len[k];
    cv::Point2d n(-d.y, d.x);
    if (n.dot((a + b) / 2 - centre) < 0) n = -n;  // outward: black inside, white outside
    // Cell size across this edge: the neighbouring edges' lengths (perspective).
    const double cell = (len[(k + 3) % 4] + len[(k + 1) % 4]) / 16;
    if (cell < o.min_cell_px) return fail("tag too small to refine");
    const double w = std::min(o.window_cells * cell, o.max_window_px);
    const int samples = std::max(6, int(len[k] * (1 - 2 * o.end_margin)));
    std::vector<cv::Point2d> base;
    std::vector<double> black, white;
    for (int i = 0; i < samples; ++i) {
      const double alpha = o.end_margin + (1 - 2 * o.end_margin) * (i + 0.5) / samples;
      const cv::Point2d p = a + alpha * (b - a);
      double vb = 0, vw = 0;
      if (!sample_bilinear(linear, p.x - 0.5 * cell * n.x, p.y - 0.5 * cell * n.y, &vb) ||
          !sample_bilinear(linear, p.x + 0.5 * cell * n.x, p.y + 0.5 * cell * n.y, &vw))
        continue;
      base.push_back(p);
      black.push_back(vb);
      white.push_back(vw);
    }
    if (base.size() < 6) return fail("edge outside the image");
    // Per-edge levels (the light changes across a tag; medians ignore noise and bits).
    const double lo = median(black), hi = median(white);
    if (hi - lo < o.min_contrast) return fail("edge contrast too low");
    std::vector<cv::Point2d> pts;
    std::vector<double> widths;
    for (const cv::Point2d& p : base) {
      double e = 0, wd = 0;
      if (edge_offset(linear, p, n, w, lo, hi, &e, &wd)) {
        pts.push_back(lens ? lens->to_ideal(p + e * n) : p + e * n);
        widths.push_back(wd);
      }
    }
    if (pts.size() < 6) return fail("too few edge points");
    double rms = 0;
    Line l = fit_line(pts, &rms);
    std::vector<cv::Point2d> kept;
    for (const cv::Point2d& q : pts)
      if (distance(l, q) <= o.outlier_px) kept.push_back(q);
    if (kept.size() < 6) return fail("edge points too scattered");
    lines[k] = fit_line(kept, &rms);
    st.edge_width_px[k] = median(widths);
    st.points_used += int(kept.size());
    ss += rms * rms * double(kept.size());
  }
  std::array<cv::Point2f, 4> out;
  for (int k = 0; k < 4; ++k) {
    cv::Point2d x;
    if (!intersect(lines[(k + 3) % 4], lines[k], &x)) return fail("edges nearly parallel");
    if (lens) x = lens->to_image(x);
    const double shift = cv::norm(x - c[k]);
    if (!(shift <= o.max_shift_px)) return fail("refined corner moved too far");
    st.max_shift_px = std::max(st.max_shift_px, shift);
    out[k] = cv::Point2f(float(x.x), float(x.y));
  }
  st.line_rms_px = std::sqrt(ss / std::max(1, st.points_used));
  *corners = out;
  return true;
}

}  // namespace mother::calib
