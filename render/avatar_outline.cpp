// render/avatar_outline.cpp — filling the outline's pockets (see avatar_outline.hpp).
#include "render/avatar_outline.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <set>

namespace mother::render {
namespace {

using P2 = Eigen::Vector2d;

double cross(const P2& o, const P2& a, const P2& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Andrew's monotone chain: the hull's vertex indices, counter-clockwise, collinear ones out.
std::vector<int> convex_hull(const std::vector<P2>& p, std::vector<int> ids) {
  std::sort(ids.begin(), ids.end(), [&](int a, int b) {
    return p[size_t(a)].x() < p[size_t(b)].x() ||
           (p[size_t(a)].x() == p[size_t(b)].x() && p[size_t(a)].y() < p[size_t(b)].y());
  });
  if (ids.size() < 3) return ids;
  std::vector<int> h(2 * ids.size());
  size_t k = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    while (k >= 2 && cross(p[size_t(h[k - 2])], p[size_t(h[k - 1])], p[size_t(ids[i])]) <= 0) --k;
    h[k++] = ids[i];
  }
  for (size_t i = ids.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(p[size_t(h[k - 2])], p[size_t(h[k - 1])], p[size_t(ids[i - 1])]) <= 0)
      --k;
    h[k++] = ids[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Shortest path of directed border edges from a to b (at most max_edges), or empty.
std::vector<int> border_path(const std::map<int, std::vector<int>>& next, int a, int b,
                             int max_edges) {
  std::map<int, int> from{{a, -1}};
  std::deque<std::pair<int, int>> q{{a, 0}};
  while (!q.empty()) {
    const auto [c, d] = q.front();
    q.pop_front();
    if (c == b) break;
    if (d >= max_edges) continue;
    const auto it = next.find(c);
    if (it == next.end()) continue;
    for (int n : it->second)
      if (!from.count(n)) from[n] = c, q.push_back({n, d + 1});
  }
  if (!from.count(b)) return {};
  std::vector<int> path;
  for (int c = b; c >= 0; c = from[c]) path.push_back(c);
  std::reverse(path.begin(), path.end());
  return path;
}

bool inside_triangle(const P2& a, const P2& b, const P2& c, const P2& x, double sign) {
  const double eps = 1e-9;
  return sign * cross(a, b, x) > eps && sign * cross(b, c, x) > eps && sign * cross(c, a, x) > eps;
}

// Ear clipping of a simple polygon (vertex ids, in order); the ears keep the polygon's order.
std::vector<std::array<int, 3>> ears(const std::vector<P2>& p, std::vector<int> poly) {
  double area = 0;
  for (size_t i = 0; i < poly.size(); ++i)
    area += cross(P2::Zero(), p[size_t(poly[i])], p[size_t(poly[(i + 1) % poly.size()])]);
  const double sign = area >= 0 ? 1 : -1;
  std::vector<std::array<int, 3>> out;
  while (poly.size() > 3) {
    // The first ear with an area; a flat one (three corners in a line) only when none has.
    size_t best = poly.size(), flat = poly.size();
    for (size_t i = 0; i < poly.size() && best == poly.size(); ++i) {
      const int a = poly[(i + poly.size() - 1) % poly.size()], b = poly[i],
                c = poly[(i + 1) % poly.size()];
      const double turn = sign * cross(p[size_t(a)], p[size_t(b)], p[size_t(c)]);
      if (turn < 0) continue;  // reflex
      bool empty = true;
      for (int x : poly)
        if (x != a && x != b && x != c)
          empty = empty &&
                  !inside_triangle(p[size_t(a)], p[size_t(b)], p[size_t(c)], p[size_t(x)], sign);
      if (!empty) continue;
      if (turn > 1e-9)
        best = i;
      else if (flat == poly.size())
        flat = i;
    }
    const bool is_flat = best == poly.size();
    if (is_flat) best = flat;
    if (best == poly.size()) return {};  // not a simple polygon: leave the pocket
    const size_t i = best;
    if (!is_flat)  // a flat corner is dropped without a triangle (no degenerate one is drawn)
      out.push_back(
          {poly[(i + poly.size() - 1) % poly.size()], poly[i], poly[(i + 1) % poly.size()]});
    poly.erase(poly.begin() + long(i));
  }
  if (std::abs(cross(p[size_t(poly[0])], p[size_t(poly[1])], p[size_t(poly[2])])) > 1e-9)
    out.push_back({poly[0], poly[1], poly[2]});
  return out;
}

bool inside_polygon(const std::vector<P2>& p, const std::vector<int>& poly, const P2& x) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const P2 &a = p[size_t(poly[i])], &b = p[size_t(poly[j])];
    if ((a.y() > x.y()) != (b.y() > x.y()) &&
        x.x() < (b.x() - a.x()) * (x.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

// The outline: directed border edges (used by one triangle, reverse by none) without a skipped
// vertex, each with its triangle.
std::map<std::pair<int, int>, int> outline_edges(const std::vector<std::array<int, 3>>& triangles,
                                                 const std::vector<uint8_t>& skip) {
  std::map<std::pair<int, int>, std::vector<int>> edge;  // directed edge -> its triangles
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      edge[{triangles[t][size_t(k)], triangles[t][size_t((k + 1) % 3)]}].push_back(int(t));
  std::map<std::pair<int, int>, int> out;
  for (const auto& [e, ts] : edge)
    if (ts.size() == 1 && !edge.count({e.second, e.first}) && !skip[size_t(e.first)] &&
        !skip[size_t(e.second)])
      out[e] = ts[0];
  return out;
}

}  // namespace

std::vector<uint8_t> outer_outline_vertices(const std::vector<P2>& frontal,
                                            const std::vector<std::array<int, 3>>& triangles,
                                            const std::vector<uint8_t>& skip) {
  std::map<int, std::vector<int>> nb;  // the outline's border edges, undirected
  for (const auto& [e, t] : outline_edges(triangles, skip)) {
    nb[e.first].push_back(e.second);
    nb[e.second].push_back(e.first);
  }
  std::vector<int> ids;
  for (const auto& [v, n] : nb) ids.push_back(v);
  std::vector<uint8_t> reached(frontal.size(), 0);
  std::deque<int> q;
  for (int v : convex_hull(frontal, ids)) reached[size_t(v)] = 1, q.push_back(v);
  while (!q.empty()) {
    const int c = q.front();
    q.pop_front();
    for (int n : nb[c])
      if (!reached[size_t(n)]) reached[size_t(n)] = 1, q.push_back(n);
  }
  return reached;
}

BorderFill fill_holes(const std::vector<Eigen::Vector3d>& pos,
                      const std::vector<std::array<int, 3>>& triangles,
                      const std::vector<uint8_t>& lip, int max_edges) {
  BorderFill fill;
  std::map<std::pair<int, int>, int> edge;  // directed edge -> triangle
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tr = triangles[t];
    for (int k = 0; k < 3; ++k) edge[{tr[size_t(k)], tr[size_t((k + 1) % 3)]}] = int(t);
  }
  std::map<int, std::vector<std::pair<int, int>>> out;  // vertex -> (next, triangle)
  for (const auto& [e, t] : edge)
    if (!edge.count({e.second, e.first})) out[e.first].push_back({e.second, t});
  struct Loop {
    std::vector<int> v;
    int triangle = -1;
    double length = 0;
  };
  // The border edge after u → v: turn round v through the triangles from u → v's, across each
  // interior edge, to the first edge out of v that is border — the loop's way on, also through a
  // vertex where two loops touch.
  auto after = [&](int u, int v) {
    int t = edge.at({u, v});
    for (int step = 0; step < 64; ++step) {
      const auto& tr = triangles[size_t(t)];
      int w = -1;
      for (int k = 0; k < 3; ++k)
        if (tr[size_t(k)] == v) w = tr[size_t((k + 1) % 3)];
      const auto back = edge.find({w, v});
      if (back == edge.end()) return w;
      t = back->second;
    }
    return -1;
  };
  std::set<std::pair<int, int>> used;
  std::vector<Loop> loops;
  for (const auto& [a, nexts] : out)
    for (const auto& [b0, t0] : nexts) {
      if (used.count({a, b0})) continue;
      Loop l;
      l.triangle = t0;
      bool ok = true;
      int u = a, v = b0;
      std::set<int> seen;
      while (true) {
        used.insert({u, v});
        ok = ok && seen.insert(u).second;  // a loop through one vertex twice is not a hole
        l.v.push_back(u);
        l.length += (pos[size_t(v)] - pos[size_t(u)]).norm();
        if (v == a || l.v.size() > 64) break;
        const int w = after(u, v);
        if (w < 0) {
          ok = false;
          break;
        }
        u = v, v = w;
      }
      if (ok && v == a) loops.push_back(l);
    }
  double longest = 0;
  for (const Loop& l : loops) longest = std::max(longest, l.length);
  double border = 0;  // all border edges' length: a hole is a small part of it
  for (const auto& [a, nexts] : out)
    for (const auto& n : nexts) border += (pos[size_t(n.first)] - pos[size_t(a)]).norm();
  for (const Loop& l : loops) {
    bool mouth = true;
    for (int i : l.v) mouth = mouth && lip[size_t(i)];
    if (l.length >= longest || l.length > 0.25 * border || mouth || l.v.size() < 3 ||
        l.v.size() > size_t(max_edges))
      continue;
    for (size_t k = 1; k + 1 < l.v.size(); ++k) {
      fill.triangles.push_back({l.v[0], l.v[k + 1], l.v[k]});
      fill.across.push_back(l.triangle);
    }
    ++fill.filled;
  }
  return fill;
}

bool OutlineOptions::check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(max_depth_mm >= 0 && max_depth_mm <= 100))
    return fail("outline max_depth_mm " + std::to_string(max_depth_mm) + " is not in [0, 100]");
  if (!(min_depth_mm >= 0 && min_depth_mm <= max_depth_mm))
    return fail("outline min_depth_mm " + std::to_string(min_depth_mm) +
                " is not in [0, max_depth_mm]");
  if (max_edges < 2 || max_edges > 64)
    return fail("outline max_edges " + std::to_string(max_edges) + " is not in [2, 64]");
  return true;
}

BorderFill fill_outline_pockets(const std::vector<P2>& frontal,
                                const std::vector<std::array<int, 3>>& triangles,
                                const std::vector<uint8_t>& skip, const OutlineOptions& o) {
  BorderFill fill;
  if (o.max_depth_mm <= 0) return fill;
  const std::map<std::pair<int, int>, int> border_triangle = outline_edges(triangles, skip);
  std::map<int, std::vector<int>> next;  // the outline's directed edges
  for (const auto& [e, t] : border_triangle) {
    next[e.first].push_back(e.second);
    next[e.second];  // an end is an outline vertex too
  }
  std::vector<int> ids;
  for (const auto& [v, n] : next) ids.push_back(v);
  fill.outline_vertices = int(ids.size());
  const std::vector<int> hull = convex_hull(frontal, ids);
  fill.hull_vertices = int(hull.size());
  if (hull.size() < 3) return fill;
  std::vector<uint8_t> used(frontal.size(), 0);  // corners of a filled pocket
  std::vector<uint8_t> on_hull(frontal.size(), 0), in_mesh(frontal.size(), 0);
  for (int v : hull) on_hull[size_t(v)] = 1;
  for (const auto& tr : triangles)
    for (int v : tr) in_mesh[size_t(v)] = 1;
  for (size_t h = 0; h < hull.size(); ++h) {
    const int a = hull[h], b = hull[(h + 1) % hull.size()];
    // The way round between two hull neighbours: the shorter direction, through no other
    // hull vertex (the other way goes round the whole face).
    std::vector<int> path = border_path(next, a, b, o.max_edges);
    const std::vector<int> back = border_path(next, b, a, o.max_edges);
    if (path.empty() || (!back.empty() && back.size() < path.size())) path = back;
    if (path.size() < 3) continue;  // the hull's edge is the outline's
    bool through_hull = false;
    for (size_t k = 1; k + 1 < path.size(); ++k)
      through_hull = through_hull || on_hull[size_t(path[k])];
    if (through_hull) continue;
    const P2 &p0 = frontal[size_t(path.front())], &p1 = frontal[size_t(path.back())];
    const P2 d = (p1 - p0).normalized();
    double depth = 0;
    for (size_t k = 1; k + 1 < path.size(); ++k) {
      const P2 r = frontal[size_t(path[k])] - p0;
      depth = std::max(depth, std::abs(r.x() * d.y() - r.y() * d.x()));
    }
    if (depth < o.min_depth_mm) continue;
    std::vector<int> poly(path.rbegin(), path.rend());  // against the border: the fill's winding
    bool ok = depth <= o.max_depth_mm;
    for (int k : path) ok = ok && !used[size_t(k)];
    for (size_t v = 0; v < frontal.size() && ok; ++v)
      if (in_mesh[v] && std::find(poly.begin(), poly.end(), int(v)) == poly.end())
        ok = !inside_polygon(frontal, poly, frontal[v]);
    std::vector<std::array<int, 3>> t =
        ok ? ears(frontal, poly) : std::vector<std::array<int, 3>>{};
    if (t.empty()) {
      ++fill.skipped;
      continue;
    }
    const int across = border_triangle.at({path[0], path[1]});
    for (const auto& tr : t) fill.triangles.push_back(tr), fill.across.push_back(across);
    for (size_t k = 1; k + 1 < path.size(); ++k) used[size_t(path[k])] = 1;
    ++fill.filled;
    fill.deepest_mm = std::max(fill.deepest_mm, depth);
  }
  return fill;
}

}  // namespace mother::render
