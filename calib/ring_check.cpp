#include "calib/ring_check.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

namespace mother::calib {

bool RingCheckOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(depth_near >= 0.1 && depth_near <= 0.9)) return bad("depth_near must be in 0.1..0.9");
  if (!(depth_far >= depth_near && depth_far <= 0.95))
    return bad("depth_far must be in depth_near..0.95");
  if (!(max_darkening >= 0.05 && max_darkening <= 0.9))
    return bad("max_darkening must be in 0.05..0.9");
  if (!(max_hidden_side >= 0 && max_hidden_side <= 1))
    return bad("max_hidden_side must be in 0..1");
  if (!(min_cell_px >= 1 && min_cell_px <= 8)) return bad("min_cell_px must be in 1..8");
  if (!(min_clearance_px >= 0 && min_clearance_px <= 4))
    return bad("min_clearance_px must be in 0..4");
  return true;
}

namespace {

struct Sample {
  double u, w, v;  // tag coordinates (cells), linear value
  int side;
};

// Least-squares plane v = a + b·u + c·w over the kept samples; false if too few.
bool fit_plane(const std::vector<Sample>& s, const std::vector<char>& keep, cv::Vec3d* p) {
  cv::Matx33d A = cv::Matx33d::zeros();
  cv::Vec3d b(0, 0, 0);
  int n = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!keep[i]) continue;
    const cv::Vec3d r(1, s[i].u, s[i].w);
    A += r * r.t();
    b += r * s[i].v;
    ++n;
  }
  if (n < 12) return false;
  return cv::solve(cv::Mat(A), cv::Mat(b), cv::Mat(*p), cv::DECOMP_CHOLESKY);
}

}  // namespace

bool white_ring_clear(const cv::Mat& linear, const RingCheckOptions& o, int cells,
                      const std::array<cv::Point2f, 4>& corners, RingCheckStats* stats,
                      const EdgeLens* lens) {
  RingCheckStats local;
  RingCheckStats& st = stats ? *stats : local;
  st = {};
  CV_Assert(linear.type() == CV_32FC1 && cells >= 3);
  const double c = cells;
  double side_px = 1e9;
  for (int k = 0; k < 4; ++k)
    side_px = std::min(side_px, double(cv::norm(corners[(k + 1) % 4] - corners[k])));
  if (side_px / c < o.min_cell_px) return true;
  // Tag coordinates (cells; the black square is [0, c]²) → work (undistorted with a lens) → image.
  std::array<cv::Point2f, 4> square{cv::Point2f(0, 0), cv::Point2f(float(c), 0),
                                    cv::Point2f(float(c), float(c)), cv::Point2f(0, float(c))};
  std::array<cv::Point2f, 4> work;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d p(corners[k].x, corners[k].y);
    const cv::Point2d q = lens ? lens->to_ideal(p) : p;
    work[k] = cv::Point2f(float(q.x), float(q.y));
  }
  const cv::Matx33d H(cv::getPerspectiveTransform(square.data(), work.data()));
  auto pos = [&](double u, double w) {
    const cv::Vec3d y = H * cv::Vec3d(u, w, 1);
    const cv::Point2d p(y[0] / y[2], y[1] / y[2]);
    return lens ? lens->to_image(p) : p;
  };
  auto value = [&](double u, double w, double* v) {
    const cv::Point2d p = pos(u, w);
    return sample_bilinear(linear, p.x, p.y, v);
  };

  // Black: the border cells' centres (median: a data bit misread is one cell among 28).
  std::vector<double> black;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j) {
      if (i != 0 && j != 0 && i != cells - 1 && j != cells - 1) continue;
      double v;
      if (value(i + 0.5, j + 0.5, &v)) black.push_back(v);
    }
  if (black.size() < size_t(2 * cells)) return true;  // mostly outside the image: not judged
  std::nth_element(black.begin(), black.begin() + black.size() / 2, black.end());
  const double lo = black[black.size() / 2];

  // Ring samples: along each side about one per pixel, at three depths across the ring, none
  // nearer the border than min_clearance_px (a foreshortened side's narrow ring is left out).
  const int along = std::max(8, int(std::lround(side_px)));
  std::vector<Sample> s;
  int outside = 0, sides = 0;
  for (int side = 0; side < 4; ++side) {
    const cv::Point2d mid[4][2] = {{{c / 2, 0}, {c / 2, -1}},
                                   {{c, c / 2}, {c + 1, c / 2}},
                                   {{c / 2, c}, {c / 2, c + 1}},
                                   {{0, c / 2}, {-1, c / 2}}};
    const double ring_px =
        cv::norm(pos(mid[side][1].x, mid[side][1].y) - pos(mid[side][0].x, mid[side][0].y));
    const double near = std::max(o.depth_near, o.min_clearance_px / ring_px);
    if (near > o.depth_far) continue;
    ++sides;
    const double depths[3] = {near, 0.5 * (near + o.depth_far), o.depth_far};
    for (int a = 0; a < along; ++a) {
      const double t = (a + 0.5) / along * c;  // along the side, over the black square's length
      for (double d : depths) {
        double u = 0, w = 0;
        switch (side) {  // 0: top (w < 0), 1: right (u > c), 2: bottom (w > c), 3: left (u < 0)
          case 0:
            u = t, w = -d;
            break;
          case 1:
            u = c + d, w = t;
            break;
          case 2:
            u = c - t, w = c + d;
            break;
          default:
            u = -d, w = c - t;
            break;
        }
        double v;
        if (!value(u, w, &v)) {
          ++outside;
          continue;
        }
        s.push_back({u, w, v, side});
      }
    }
  }
  if (outside > 0 || sides < 2 || s.size() < 24) return true;  // not all in view: not judged
  st.checked = true;
  st.samples = int(s.size());

  // White: a plane over the ring, refitted with the clearly dark samples trimmed away.
  std::vector<double> vals;
  for (const Sample& q : s) vals.push_back(q.v);
  std::nth_element(vals.begin(), vals.begin() + vals.size() * 3 / 4, vals.end());
  const double hi0 = vals[vals.size() * 3 / 4];
  if (!(hi0 - lo > 0.02)) {
    st.why = "no contrast between the black border and the white ring";
    return false;
  }
  std::vector<char> keep(s.size(), 1);
  cv::Vec3d plane(hi0, 0, 0);
  for (int pass = 0; pass < 3; ++pass) {
    for (size_t i = 0; i < s.size(); ++i) {
      const double white = plane[0] + plane[1] * s[i].u + plane[2] * s[i].w;
      keep[i] = s[i].v >= white - 0.1 * (white - lo);
    }
    if (!fit_plane(s, keep, &plane)) break;
  }
  int count[4] = {0, 0, 0, 0}, hidden[4] = {0, 0, 0, 0};
  for (const Sample& q : s) {
    const double white = plane[0] + plane[1] * q.u + plane[2] * q.w;
    ++count[q.side];
    if (q.v < white - o.max_darkening * (white - lo)) ++hidden[q.side], ++st.hidden;
  }
  int worst = 0;
  for (int k = 0; k < 4; ++k) {
    const double f = count[k] ? double(hidden[k]) / count[k] : 0;
    if (f > st.worst_side_fraction) st.worst_side_fraction = f, worst = k;
  }
  if (st.worst_side_fraction <= o.max_hidden_side) return true;
  static const char* kSide[4] = {"corners 0-1", "corners 1-2", "corners 2-3", "corners 3-0"};
  std::ostringstream why;
  why << "white ring hidden along the side of " << kSide[worst] << " ("
      << std::lround(100 * st.worst_side_fraction) << " % of its samples dark)";
  st.why = why.str();
  return false;
}

}  // namespace mother::calib
