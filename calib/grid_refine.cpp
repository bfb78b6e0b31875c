#include "calib/grid_refine.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "calib/refine.hpp"

namespace mother::calib {

bool GridRefineOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(min_cell_px >= 1.5 && min_cell_px <= 8)) return bad("min_cell_px must be in 1.5..8");
  if (!(window_cells >= 0.2 && window_cells <= 0.5)) return bad("window_cells must be in 0.2..0.5");
  if (!(max_window_px >= 1 && max_window_px <= 6)) return bad("max_window_px must be in 1..6");
  if (!(end_margin_px >= 0.5 && end_margin_px <= 4)) return bad("end_margin_px must be in 0.5..4");
  if (!(point_spacing_px >= 0.25 && point_spacing_px <= 3))
    return bad("point_spacing_px must be in 0.25..3");
  if (!(class_margin >= 0.05 && class_margin <= 0.45))
    return bad("class_margin must be in 0.05..0.45");
  if (!(outlier_px >= 0.05 && outlier_px <= 2)) return bad("outlier_px must be in 0.05..2");
  if (!(max_shift_px >= 0.05 && max_shift_px <= 3)) return bad("max_shift_px must be in 0.05..3");
  if (iterations < 2 || iterations > 30) return bad("iterations must be in 2..30");
  if (!(max_border_offset_px >= 0.05 && max_border_offset_px <= 2))
    return bad("max_border_offset_px must be in 0.05..2");
  if (min_bias_points < 8 || min_bias_points > 1000)
    return bad("min_bias_points must be in 8..1000");
  if (!(max_bias_sd_px >= 0.002 && max_bias_sd_px <= 0.2))
    return bad("max_bias_sd_px must be in 0.002..0.2");
  if (!(max_edge_bias_px >= 0.05 && max_edge_bias_px <= 1))
    return bad("max_edge_bias_px must be in 0.05..1");
  return true;
}

namespace {

using V2 = Eigen::Vector2d;
using Quad = std::array<V2, 4>;

// The homography taking from[k] to to[k] (h33 = 1; a tag's quad is never degenerate here).
Eigen::Matrix3d homography4(const Quad& from, const Quad& to) {
  Eigen::Matrix<double, 8, 8> A;
  Eigen::Matrix<double, 8, 1> b;
  for (int k = 0; k < 4; ++k) {
    const double x = from[k].x(), y = from[k].y(), u = to[k].x(), v = to[k].y();
    A.row(2 * k) << x, y, 1, 0, 0, 0, -u * x, -u * y;
    A.row(2 * k + 1) << 0, 0, 0, x, y, 1, -v * x, -v * y;
    b(2 * k) = u, b(2 * k + 1) = v;
  }
  const Eigen::Matrix<double, 8, 1> h = A.partialPivLu().solve(b);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1;
  return H;
}

V2 apply(const Eigen::Matrix3d& H, const V2& x) {
  const Eigen::Vector3d y = H * x.homogeneous();
  return y.head<2>() / y.z();
}

cv::Point2d cvp(const V2& v) { return {v.x(), v.y()}; }
V2 eig(const cv::Point2d& p) { return {p.x, p.y}; }

// An edge point: where it was measured (work coordinates: ideal with a lens) and its grid line
// (tag coordinate `axis` = `k`); `scale`: work px per tag unit across the line.
struct EdgePoint {
  V2 x;
  int axis = 0;
  double k = 0, scale = 1;
  bool border = false;
  bool used = true;
  double polarity = 1;  // +1: the white cell is on the line's + side (tag coordinate > k)
};

// Plane v = a + b·u + c·w over tag coordinates, least squares with one pass of outlier removal.
struct Plane {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double at(const V2& q) const { return p(0) + p(1) * q.x() + p(2) * q.y(); }
};

bool fit_plane(const std::vector<std::pair<V2, double>>& s, Plane* out) {
  std::vector<bool> keep(s.size(), true);
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d r(1, s[i].first.x(), s[i].first.y());
      A += r * r.transpose(), b += r * s[i].second, ++n;
    }
    if (n < 6) return false;
    out->p = A.ldlt().solve(b);
    double ss = 0;
    for (size_t i = 0; i < s.size(); ++i)
      if (keep[i]) ss += std::pow(s[i].second - out->at(s[i].first), 2);
    const double lim = 2.5 * std::sqrt(ss / n) + 1e-6;
    for (size_t i = 0; i < s.size(); ++i)
      keep[i] = std::abs(s[i].second - out->at(s[i].first)) <= lim;
  }
  return true;
}

}  // namespace

bool refine_tag_grid(const cv::Mat& linear, const GridRefineOptions& o, int cells,
                     std::array<cv::Point2f, 4>* corners, GridRefineStats* stats,
                     const EdgeLens* lens, std::optional<double> fixed_edge_bias) {
  GridRefineStats local;
  GridRefineStats& st = stats ? *stats : local;
  st = {};
  auto fail = [&](const char* why) {
    st.why_not = why;
    return false;
  };
  CV_Assert(linear.type() == CV_32FC1 && cells >= 3);
  const double c = cells;
  const Quad square{V2(0, 0), V2(c, 0), V2(c, c), V2(0, c)};
  Quad start;  // work coordinates
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d p((*corners)[k].x, (*corners)[k].y);
    start[k] = eig(lens ? lens->to_ideal(p) : p);
  }
  const Eigen::Matrix3d H0 = homography4(square, start);
  auto work = [&](const V2& q) { return apply(H0, q); };  // tag → work coordinates
  auto image = [&](const V2& q) {                         // tag → image pixels
    const V2 w = work(q);
    return lens ? eig(lens->to_image(cvp(w))) : w;
  };

  // Cell values (mean of 3×3 samples around the centre), cells −1..c in each direction.
  const int n = cells + 2;
  std::vector<double> val(n * n, -1);
  auto at = [&](int i, int j) -> double& { return val[(j + 1) * n + (i + 1)]; };
  for (int j = -1; j <= cells; ++j)
    for (int i = -1; i <= cells; ++i) {
      double sum = 0;
      int m = 0;
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b) {
          const V2 p = image(V2(i + 0.5 + 0.1 * a, j + 0.5 + 0.1 * b));
          double v;
          if (sample_bilinear(linear, p.x(), p.y(), &v)) sum += v, ++m;
        }
      if (m == 9) at(i, j) = sum / 9;
    }
  auto ring = [&](int i, int j) { return i == -1 || j == -1 || i == cells || j == cells; };
  auto border = [&](int i, int j) {
    return !ring(i, j) && (i == 0 || j == 0 || i == cells - 1 || j == cells - 1);
  };
  std::vector<std::pair<V2, double>> bs, ws;
  for (int j = -1; j <= cells; ++j)
    for (int i = -1; i <= cells; ++i) {
      if (at(i, j) < 0) continue;
      if (border(i, j)) bs.push_back({V2(i + 0.5, j + 0.5), at(i, j)});
      if (ring(i, j)) ws.push_back({V2(i + 0.5, j + 0.5), at(i, j)});
    }
  Plane black, white;
  if (!fit_plane(bs, &black) || !fit_plane(ws, &white)) return fail("tag partly outside the image");

  // Classes: 0 black, 1 white, −1 unclear (or outside the image).
  std::vector<int> cls(n * n, -1);
  auto cl = [&](int i, int j) -> int& { return cls[(j + 1) * n + (i + 1)]; };
  int misread = 0;
  for (int j = -1; j <= cells; ++j)
    for (int i = -1; i <= cells; ++i) {
      if (at(i, j) < 0) continue;
      const V2 q(i + 0.5, j + 0.5);
      const double lo = black.at(q), hi = white.at(q);
      if (hi - lo < 0.02) continue;
      const double f = (at(i, j) - lo) / (hi - lo);
      cl(i, j) = f < 0.5 - o.class_margin ? 0 : f > 0.5 + o.class_margin ? 1 : -1;
      if ((border(i, j) && cl(i, j) != 0) || (ring(i, j) && cl(i, j) != 1)) ++misread;
    }
  if (misread > 2) return fail("border not black or ring not white");

  // Edge points along every black/white boundary, line by line (axis 0: u = k, 1: w = k).
  std::vector<EdgePoint> pts;
  for (int axis = 0; axis < 2; ++axis)
    for (int k = 0; k <= cells; ++k) {
      auto cell = [&](int side, int j) {
        return axis == 0 ? cl(k - 1 + side, j) : cl(j, k - 1 + side);
      };
      auto tag = [&](double across, double along) {
        return axis == 0 ? V2(across, along) : V2(along, across);
      };
      int j = 0;
      while (j < cells) {
        const int a = cell(0, j), b = cell(1, j);
        if (a < 0 || b < 0 || a == b) {
          ++j;
          continue;
        }
        int j1 = j;  // run [j, j1] of the same polarity
        while (j1 + 1 < cells && cell(0, j1 + 1) == a && cell(1, j1 + 1) == b) ++j1;
        const double len_px = (image(tag(k, j1 + 1)) - image(tag(k, j))).norm();
        const double px_per_unit = len_px / (j1 + 1 - j);
        const double m = o.end_margin_px / px_per_unit;
        const double from = j + m, to = j1 + 1 - m;
        const int count = int((to - from) * px_per_unit / o.point_spacing_px);
        for (int s = 0; s < count; ++s) {
          const double along = from + (to - from) * (s + 0.5) / count;
          const V2 q = tag(k, along);
          const V2 t = (image(tag(k, along + 0.05)) - image(tag(k, along - 0.05))).normalized();
          const V2 dark = image(tag(k - 0.5 + a, along)), bright = image(tag(k - 0.5 + b, along));
          V2 nrm(-t.y(), t.x());
          if (nrm.dot(bright - dark) < 0) nrm = -nrm;  // from the black cell to the white one
          const double cell_px = (bright - dark).norm();
          if (cell_px < o.min_cell_px) {
            if (k == 0 || k == cells) return fail("border cells too narrow");
            continue;
          }
          const double w = std::min(o.window_cells * cell_px, o.max_window_px);
          const V2 p = image(q);
          double e = 0;
          if (!edge_offset(linear, cvp(p), cvp(nrm), w, black.at(q), white.at(q), &e)) continue;
          EdgePoint ep;
          const V2 xi = p + e * nrm;
          ep.x = lens ? eig(lens->to_ideal(cvp(xi))) : xi;
          ep.axis = axis, ep.k = k, ep.border = (k == 0 || k == cells);
          ep.polarity = b == 1 ? 1 : -1;
          ep.scale = (work(tag(k + 0.5, along)) - work(tag(k - 0.5, along))).norm();
          pts.push_back(ep);
        }
        j = j1 + 1;
      }
    }
  int border_pts = 0;
  for (const EdgePoint& p : pts) border_pts += p.border;
  if (border_pts < 24) return fail("too few border edge points");

  // Gauss–Newton over the four work-coordinate corners and the edge bias δ (x(8)): residual =
  // image distance to the line, less δ towards the white side. δ is free only when boundaries
  // of both polarities pin it apart from the tag's size: the interior ones (the border's inner
  // side, the data bits), whose white side faces the other way from the outer border's.
  int interior = 0;
  for (const EdgePoint& p : pts) interior += !p.border;
  const bool bias_free = !fixed_edge_bias && o.fit_edge_bias && interior >= o.min_bias_points;
  Eigen::Matrix<double, 9, 1> x;
  for (int k = 0; k < 4; ++k) x.segment<2>(2 * k) = start[k];
  x(8) = fixed_edge_bias ? *fixed_edge_bias : 0;
  auto residuals = [&](const Eigen::Matrix<double, 9, 1>& params, Eigen::VectorXd* r) {
    Quad q;
    for (int k = 0; k < 4; ++k) q[k] = params.segment<2>(2 * k);
    const Eigen::Matrix3d Hinv = homography4(q, square);
    r->resize(Eigen::Index(pts.size()));
    for (size_t i = 0; i < pts.size(); ++i) {
      const V2 t = apply(Hinv, pts[i].x);
      (*r)(Eigen::Index(i)) =
          pts[i].used ? (t(pts[i].axis) - pts[i].k) * pts[i].scale - pts[i].polarity * params(8)
                      : 0;
    }
  };
  Eigen::VectorXd r, r2;
  Eigen::MatrixXd J(Eigen::Index(pts.size()), 9);  // numeric Jacobian, reused every step
  Eigen::MatrixXd JtJ;
  // Gauss–Newton from x (np = 8: δ held; 9: δ fitted too); `drop`: after the first step, leave
  // out the points that do not fit.
  auto solve = [&](Eigen::Matrix<double, 9, 1>* x, int np, bool drop) {
    for (int it = 0; it < o.iterations; ++it) {
      residuals(*x, &r);
      if (drop && it == 1)
        for (size_t i = 0; i < pts.size(); ++i)
          if (std::abs(r(Eigen::Index(i))) > o.outlier_px)
            pts[i].used = false, r(Eigen::Index(i)) = 0;
      for (int p = 0; p < np; ++p) {
        Eigen::Matrix<double, 9, 1> y = *x;
        y(p) += 1e-4;
        residuals(y, &r2);
        J.col(p) = (r2 - r) / 1e-4;
      }
      JtJ = J.leftCols(np).transpose() * J.leftCols(np);
      const Eigen::VectorXd dx = JtJ.ldlt().solve(-J.leftCols(np).transpose() * r);
      if (!dx.allFinite()) return false;
      x->head(np) += dx;
      if (dx.norm() < 1e-7) break;
    }
    return true;
  };
  const int np = bias_free ? 9 : 8;
  if (!solve(&x, np, true)) return fail("grid fit singular");
  residuals(x, &r);
  if (bias_free) {  // δ's standard deviation from the fit's Jacobian and residuals
    double ss = 0;
    int m = 0;
    for (size_t i = 0; i < pts.size(); ++i)
      if (pts[i].used) ss += r(Eigen::Index(i)) * r(Eigen::Index(i)), ++m;
    const Eigen::MatrixXd cov = JtJ.inverse() * (ss / std::max(1, m - 9));
    st.edge_bias_sd_px = std::sqrt(std::max(0.0, cov(8, 8)));
    if (!(st.edge_bias_sd_px <= o.max_bias_sd_px) || !(std::abs(x(8)) <= o.max_edge_bias_px)) {
      x(8) = 0;  // not pinned down: refit with no bias (the caller may pass one)
      for (auto& p : pts) p.used = true;
      for (int k = 0; k < 4; ++k) x.segment<2>(2 * k) = start[k];
      if (!solve(&x, 8, true)) return fail("grid fit singular");
      residuals(x, &r);
    } else {
      st.edge_bias_fitted = true;
    }
  }
  st.edge_bias_px = x(8);
  // Is each side of the outer border where the rest of the tag puts it? Each side in turn is
  // left out and the homography refitted to the other three and the interior boundaries: an
  // occluder covering part of the black border (or of the ring) moves that side's edge only.
  if (o.check_border) {
    auto side_of = [&](const EdgePoint& e) {
      return !e.border ? -1 : e.axis == 1 ? (e.k == 0 ? 0 : 2) : (e.k == 0 ? 3 : 1);
    };
    std::vector<bool> was(pts.size());
    int cnt[4] = {0, 0, 0, 0};
    for (size_t i = 0; i < pts.size(); ++i) {
      was[i] = pts[i].used;
      if (side_of(pts[i]) >= 0) ++cnt[side_of(pts[i])];
    }
    static const char* kSide[4] = {"0-1", "1-2", "2-3", "3-0"};
    for (int k = 0; k < 4; ++k) {
      if (cnt[k] < 4) continue;
      for (size_t i = 0; i < pts.size(); ++i) pts[i].used = was[i] && side_of(pts[i]) != k;
      Eigen::Matrix<double, 9, 1> xk = x;
      if (!solve(&xk, 8, false)) continue;
      for (size_t i = 0; i < pts.size(); ++i) pts[i].used = side_of(pts[i]) == k;
      residuals(xk, &r2);
      double sum = 0;
      for (size_t i = 0; i < pts.size(); ++i) sum += r2(Eigen::Index(i));
      const double off = std::abs(sum / cnt[k]);
      if (off > st.border_offset_px) st.border_offset_px = off, st.border_side = kSide[k];
      st.border_checked = true;
    }
    for (size_t i = 0; i < pts.size(); ++i) pts[i].used = was[i];
    residuals(x, &r);
  }
  int used = 0, used_border = 0;
  double ss = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    if (pts[i].used)
      ++used, used_border += pts[i].border, ss += r(Eigen::Index(i)) * r(Eigen::Index(i));
  if (used_border < 24) return fail("too few border edge points fit");
  std::array<cv::Point2f, 4> out;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d w(x(2 * k), x(2 * k + 1));
    const cv::Point2d p = lens ? lens->to_image(w) : w;
    const double shift = cv::norm(p - cv::Point2d((*corners)[k].x, (*corners)[k].y));
    if (!(shift <= o.max_shift_px)) return fail("grid fit moved a corner too far");
    st.max_shift_px = std::max(st.max_shift_px, shift);
    out[k] = cv::Point2f(float(p.x), float(p.y));
  }
  st.points_used = used, st.border_points = used_border;
  st.rms_px = std::sqrt(ss / std::max(1, used));
  *corners = out;
  return true;
}

void shift_quad_sides(std::array<cv::Point2f, 4>* corners, double outward_px) {
  std::array<cv::Point2d, 4> c;
  for (int k = 0; k < 4; ++k) c[k] = (*corners)[k];
  for (int k = 0; k < 4; ++k)  // the calibration's model of the same shift (refine.hpp)
    (*corners)[k] = cv::Point2f(c[k] + outward_px * detail::corner_bias_direction(c.data(), k));
}

}  // namespace mother::calib
