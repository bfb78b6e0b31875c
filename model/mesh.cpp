#include "model/mesh.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <string>

namespace mother::model {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kL01 = kFirstLip, kL02 = kFirstLip + 1;
constexpr int kRingBeads = 15;
constexpr double kUnwrapAxisX = -60;  // mm: the unwrapping cylinder's axis, behind the incisors

struct Contour {
  std::vector<int> lip;   // lip indices 0..29 (L-number − 1)
  std::vector<double> s;  // nominal positions along the mouth
};

Contour contour(int first, int last, std::vector<double> s) {
  Contour c;
  for (int i = first; i <= last; ++i) c.lip.push_back(i - 1);
  c.s = std::move(s);
  return c;
}

// Weights over the 30 lip points of the contour's position at s (corner blend + (1−s²)·LS
// quadratic through the interior points).
Eigen::VectorXd contour_weights(const Contour& c, double s) {
  const int n = int(c.s.size()), deg = std::min(n - 1, 4);
  Eigen::MatrixXd V(n, deg + 1);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k <= deg; ++k) V(j, k) = std::pow(c.s[j], k);
  const Eigen::MatrixXd G = (V.transpose() * V).ldlt().solve(V.transpose());  // (deg+1) × n
  Eigen::RowVectorXd vs(deg + 1);
  for (int k = 0; k <= deg; ++k) vs(k) = std::pow(s, k);
  const Eigen::RowVectorXd q = vs * G;  // q(s) = Σ q_j r_j
  Eigen::VectorXd w = Eigen::VectorXd::Zero(kLipPoints);
  w(0) += (1 - s) / 2;
  w(1) += (1 + s) / 2;
  for (int j = 0; j < n; ++j) {
    const double sj = c.s[j], k = (1 - s * s) * q(j) / (1 - sj * sj);
    w(c.lip[j]) += k;
    w(0) -= k * (1 - sj) / 2;
    w(1) -= k * (1 + sj) / 2;
  }
  return w;
}

// Vertex of the lip grid at (lip l, column c = 0..C, row r = 0..R): the corners L01 / L02 at
// c = 0 / C, else the interpolated vertices, lip-major, then column, then row.
int lip_vertex(int C, int R, int l, int c, int r) {
  if (c == 0) return kL01;
  if (c == C) return kL02;
  return kPoints + l * (C - 1) * (R + 1) + (c - 1) * (R + 1) + r;
}

Eigen::Vector2d unwrap(const Eigen::Vector3d& p) {
  const double r = 70;  // mm, arc-length scale (any value: Delaunay is scale-invariant in u only)
  return {r * std::atan2(p.y(), p.x() - kUnwrapAxisX), p.z()};
}

}  // namespace

Topology build_topology(const PointSet& ref) {
  Topology t;
  const int C = t.lip_cols, R = t.lip_rows;
  const std::vector<double> s7 = {-.75, -.5, -.25, 0, .25, .5, .75}, s5 = {-.6, -.3, 0, .3, .6},
                            s3 = {-.4, 0, .4};
  // [lip][outer, anterior, inner]
  const Contour cs[2][3] = {{contour(3, 9, s7), contour(25, 27, s3), contour(15, 19, s5)},
                            {contour(10, 14, s5), contour(28, 30, s3), contour(20, 24, s5)}};
  const int per_lip = (C - 1) * (R + 1);
  t.lip_weights = Eigen::MatrixXd::Zero(2 * per_lip, kLipPoints);
  for (int l = 0; l < 2; ++l)
    for (int c = 1; c < C; ++c) {
      const double s = -1 + 2.0 * c / C;
      const Eigen::VectorXd w0 = contour_weights(cs[l][0], s), w1 = contour_weights(cs[l][1], s),
                            w2 = contour_weights(cs[l][2], s);
      for (int r = 0; r <= R; ++r) {
        const double u = double(r) / R;
        const double l0 = 2 * (u - .5) * (u - 1), l1 = -4 * u * (u - 1), l2 = 2 * u * (u - .5);
        t.lip_weights.row(l * per_lip + (c - 1) * (R + 1) + r) =
            (l0 * w0 + l1 * w1 + l2 * w2).transpose();
      }
    }
  auto vid = [&](int l, int c, int r) { return lip_vertex(C, R, l, c, r); };
  for (int l = 0; l < 2; ++l)
    for (int c = 0; c < C; ++c)
      for (int r = 0; r < R; ++r)
        t.quads.push_back({vid(l, c, r), vid(l, c + 1, r), vid(l, c + 1, r + 1), vid(l, c, r + 1)});

  // Sewing band: lip outer boundary loop ↔ ring of the beads nearest the mouth.
  const std::vector<Eigen::Vector3d> V = mesh_vertices(t, ref);
  std::vector<int> loop;
  for (int c = 0; c <= C; ++c) loop.push_back(vid(0, c, 0));
  for (int c = C - 1; c >= 1; --c) loop.push_back(vid(1, c, 0));
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (int v : loop) centre += unwrap(V[v]);
  centre /= double(loop.size());
  Eigen::Vector3d centre3 = Eigen::Vector3d::Zero();
  for (int v : loop) centre3 += V[v];
  centre3 /= double(loop.size());
  std::vector<int> beads;
  for (int b = 0; b < kBeads; ++b)
    if (ref.valid[b]) beads.push_back(b);
  std::sort(beads.begin(), beads.end(), [&](int a, int b) {
    return (V[a] - centre3).squaredNorm() < (V[b] - centre3).squaredNorm();
  });
  std::vector<int> ring(beads.begin(), beads.begin() + kRingBeads);
  auto angle = [&](int v) {
    const Eigen::Vector2d d = unwrap(V[v]) - centre;
    return std::atan2(d.y(), d.x());
  };
  const double a0 = angle(loop[0]);
  auto rel = [&](int v) {
    double a = angle(v) - a0;
    while (a < 0) a += 2 * kPi;
    while (a >= 2 * kPi) a -= 2 * kPi;
    return a;
  };
  // Orient the lip loop so that its relative angles increase.
  if (rel(loop[1]) > kPi) std::reverse(loop.begin() + 1, loop.end());
  std::vector<double> la;
  for (int v : loop) la.push_back(rel(v));
  la.push_back(2 * kPi);
  std::sort(ring.begin(), ring.end(), [&](int a, int b) { return rel(a) < rel(b); });
  std::vector<int> sk;
  std::vector<double> sa;
  sk.push_back(ring.back());
  sa.push_back(rel(ring.back()) - 2 * kPi);
  for (int v : ring) sk.push_back(v), sa.push_back(rel(v));
  const int nl = int(loop.size()), ns = kRingBeads;
  for (int i = 0, j = 0; i < nl || j < ns;) {
    const bool lip_next = j == ns || (i < nl && la[i + 1] < sa[j + 1]);
    if (lip_next) {
      t.sewing.push_back({loop[i], loop[(i + 1) % nl], sk[j]});
      ++i;
    } else {
      t.sewing.push_back({loop[i % nl], sk[j + 1], sk[j]});
      ++j;
    }
  }

  // Skin: Delaunay over the beads in the unwrapping, minus the inside of the ring.
  std::vector<cv::Point2f> ring_poly;
  for (int v : ring) {
    const Eigen::Vector2d u = unwrap(V[v]);
    ring_poly.push_back(cv::Point2f(float(u.x()), float(u.y())));
  }
  std::vector<cv::Point2f> pts, used_pts;  // pts per bead slot; an unused slot far away
  for (int b = 0; b < kBeads; ++b) {
    const Eigen::Vector2d u = unwrap(V[b]);
    pts.push_back(ref.valid[b] ? cv::Point2f(float(u.x()), float(u.y())) : cv::Point2f(1e9f, 1e9f));
    if (ref.valid[b]) used_pts.push_back(pts.back());
  }
  cv::Rect2f box = cv::boundingRect(used_pts);
  cv::Subdiv2D sd(
      cv::Rect(int(box.x) - 10, int(box.y) - 10, int(box.width) + 20, int(box.height) + 20));
  for (const auto& p : used_pts) sd.insert(p);
  std::vector<cv::Vec6f> tris;
  sd.getTriangleList(tris);
  auto nearest = [&](float x, float y) {
    int best = -1;
    double bd = 1e9;
    for (int b = 0; b < kBeads; ++b) {
      const double d = std::hypot(pts[b].x - x, pts[b].y - y);
      if (d < bd) bd = d, best = b;
    }
    return bd < 1e-3 ? best : -1;
  };
  for (const cv::Vec6f& tr : tris) {
    const int a = nearest(tr[0], tr[1]), b = nearest(tr[2], tr[3]), c = nearest(tr[4], tr[5]);
    if (a < 0 || b < 0 || c < 0) continue;  // a corner of Subdiv2D's outer triangle
    const cv::Point2f g((tr[0] + tr[2] + tr[4]) / 3, (tr[1] + tr[3] + tr[5]) / 3);
    if (cv::pointPolygonTest(ring_poly, g, false) > 0) continue;
    t.skin.push_back({a, b, c});
  }
  return t;
}

bool Topology::check(std::string* why) const {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  const int C = lip_cols, R = lip_rows;
  if (C < 2 || C > kMaxLipGrid)
    return bad("'topology.lip_cols' must be in 2.." + std::to_string(kMaxLipGrid) + " (got " +
               std::to_string(C) + ")");
  if (R < 1 || R > kMaxLipGrid)
    return bad("'topology.lip_rows' must be in 1.." + std::to_string(kMaxLipGrid) + " (got " +
               std::to_string(R) + ")");
  const std::string grid = "'topology.lip_cols' x 'topology.lip_rows' (" + std::to_string(C) +
                           " x " + std::to_string(R) + ") disagree with ";
  const int64_t nq = 2 * int64_t(C) * R;
  if (int64_t(quads.size()) != nq)
    return bad(grid + "the " + std::to_string(quads.size()) +
               " 'topology.quads' (expected 2 x lip_cols x lip_rows = " + std::to_string(nq) + ")");
  const int64_t rows = 2 * int64_t(C - 1) * (R + 1);
  if (lip_weights.rows() != rows || lip_weights.cols() != kLipPoints)
    return bad(grid + "the " + std::to_string(lip_weights.rows()) +
               " rows of 'topology.lip_weights' (expected 2 x (lip_cols - 1) x (lip_rows + 1) = " +
               std::to_string(rows) + " rows of " + std::to_string(kLipPoints) + ")");
  if (!lip_weights.allFinite()) return bad("'topology.lip_weights' must be finite numbers");
  size_t q = 0;
  for (int l = 0; l < 2; ++l)
    for (int c = 0; c < C; ++c)
      for (int r = 0; r < R; ++r, ++q) {
        const std::array<int, 4> want = {lip_vertex(C, R, l, c, r), lip_vertex(C, R, l, c + 1, r),
                                         lip_vertex(C, R, l, c + 1, r + 1),
                                         lip_vertex(C, R, l, c, r + 1)};
        if (quads[q] != want)
          return bad("'topology.quads' entry " + std::to_string(q) +
                     " is not the lip grid's quad (lip " + std::to_string(l) + ", column " +
                     std::to_string(c) + ", row " + std::to_string(r) + ")");
      }
  const int nv = vertex_count();
  auto cells_ok = [&](const std::vector<std::array<int, 3>>& cells, const char* key) {
    for (size_t i = 0; i < cells.size(); ++i)
      for (int v : cells[i])
        if (v < 0 || v >= nv)
          return bad(std::string("'topology.") + key + "' entry " + std::to_string(i) +
                     ": vertex " + std::to_string(v) + " not in 0.." + std::to_string(nv - 1));
    return true;
  };
  return cells_ok(sewing, "sewing") && cells_ok(skin, "skin");
}

std::vector<Eigen::Vector3d> mesh_vertices(const Topology& t, const PointSet& p) {
  std::vector<Eigen::Vector3d> v(t.vertex_count());
  for (int i = 0; i < kPoints; ++i)
    v[i] = p.valid[i] ? p.x[i] : Eigen::Vector3d::Constant(std::nan(""));
  Eigen::MatrixXd L(kLipPoints, 3);
  for (int i = 0; i < kLipPoints; ++i) L.row(i) = v[kFirstLip + i].transpose();
  const Eigen::MatrixXd E = t.lip_weights * L;
  for (int r = 0; r < E.rows(); ++r) v[kPoints + r] = E.row(r).transpose();
  return v;
}

}  // namespace mother::model
