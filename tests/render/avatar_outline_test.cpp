// Tests of the avatar's border (render/avatar_outline.hpp) on small meshes made here: a square
// grid with a V-shaped notch cut into its top edge, and a grid with a hole. The notch is filled
// to the convex hull, wound like the grid; a notch deeper than the limit, or a grid without one,
// is left; the hole is closed; bad options are refused.
#include "render/avatar_outline.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>

namespace mother::render {
namespace {

using Tri = std::array<int, 3>;

// An n×n grid of unit squares (vertex (i, j) at x = i, y = j), each split into two
// counter-clockwise triangles; the squares for which `drop` is true are left out.
struct Grid {
  std::vector<Eigen::Vector2d> xy;
  std::vector<Tri> tris;
};
template <class Drop>
Grid grid(int n, Drop drop) {
  Grid g;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) g.xy.push_back({double(i), double(j)});
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (drop(i, j)) continue;
      g.tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      g.tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return g;
}

double signed_area(const std::vector<Eigen::Vector2d>& p, const Tri& t) {
  const Eigen::Vector2d a = p[size_t(t[1])] - p[size_t(t[0])],
                        b = p[size_t(t[2])] - p[size_t(t[0])];
  return 0.5 * (a.x() * b.y() - a.y() * b.x());
}

// Every directed edge used at most once: the fill agrees with its neighbours' winding.
int edges_used_twice(const std::vector<Tri>& tris) {
  std::map<std::pair<int, int>, int> n;
  for (const Tri& t : tris)
    for (int k = 0; k < 3; ++k) ++n[{t[size_t(k)], t[size_t((k + 1) % 3)]}];
  int twice = 0;
  for (const auto& [e, c] : n) twice += c > 1;
  return twice;
}

TEST(AvatarOutline, NotchIsFilledToTheHull) {
  // 6×6 grid; the top row's two middle squares and the one below them removed: a notch 2 wide
  // and 2 deep whose corners are all on the border, its mouth the top edge from x = 2 to 4.
  const int n = 6;
  Grid g =
      grid(n, [](int i, int j) { return (j == 5 && (i == 2 || i == 3)) || (j == 4 && i == 2); });
  const std::vector<uint8_t> skip(g.xy.size(), 0);
  const BorderFill f = fill_outline_pockets(g.xy, g.tris, skip, {});
  std::printf(
      "[outline] grid notch: %d pocket(s), %zu triangles, deepest %.2f, %d hull vertices "
      "of %d\n",
      f.filled, f.triangles.size(), f.deepest_mm, f.hull_vertices, f.outline_vertices);
  EXPECT_EQ(f.filled, 1);
  EXPECT_EQ(f.skipped, 0);
  EXPECT_NEAR(f.deepest_mm, 2.0, 1e-9) << "got " << f.deepest_mm << ", expected 2";
  ASSERT_EQ(f.triangles.size(), f.across.size());
  double area = 0;
  for (const Tri& t : f.triangles) {
    EXPECT_GT(signed_area(g.xy, t), 0) << "a fill triangle is wound against the grid";
    area += signed_area(g.xy, t);
  }
  EXPECT_NEAR(area, 3.0, 1e-9) << "got " << area << ", expected the 3 squares removed";
  std::vector<Tri> all = g.tris;
  all.insert(all.end(), f.triangles.begin(), f.triangles.end());
  EXPECT_EQ(edges_used_twice(all), 0);
  for (int a : f.across) EXPECT_TRUE(a >= 0 && a < int(g.tris.size()));
  // Filled once, nothing is left: a second pass finds no pocket.
  EXPECT_EQ(fill_outline_pockets(g.xy, all, skip, {}).filled, 0);
}

TEST(AvatarOutline, DeepNotchesConvexMeshesAndSkippedVerticesAreLeft) {
  const int n = 6;
  Grid g =
      grid(n, [](int i, int j) { return (j == 5 && (i == 2 || i == 3)) || (j == 4 && i == 2); });
  const std::vector<uint8_t> none(g.xy.size(), 0);
  OutlineOptions shallow;
  shallow.max_depth_mm = 1.5;
  shallow.min_depth_mm = 0.3;
  const BorderFill deep = fill_outline_pockets(g.xy, g.tris, none, shallow);
  EXPECT_EQ(deep.filled, 0);
  EXPECT_EQ(deep.skipped, 1);
  OutlineOptions off;
  off.max_depth_mm = 0;
  EXPECT_TRUE(fill_outline_pockets(g.xy, g.tris, none, off).triangles.empty());
  // Skipped vertices (the lips') are not the outline: skipping the notch's corners leaves it.
  std::vector<uint8_t> skip(g.xy.size(), 0);
  for (int v : {3 + 5 * 7, 3 + 4 * 7, 2 + 4 * 7}) skip[size_t(v)] = 1;
  EXPECT_EQ(fill_outline_pockets(g.xy, g.tris, skip, {}).filled, 0);
  Grid full = grid(n, [](int, int) { return false; });
  EXPECT_EQ(
      fill_outline_pockets(full.xy, full.tris, std::vector<uint8_t>(full.xy.size(), 0), {}).filled,
      0);
}

TEST(AvatarOutline, HoleIsClosedAndTheMouthIsNot) {
  const int n = 6;
  Grid g = grid(n, [](int i, int j) { return (i == 2 && j == 2) || (i == 3 && j == 2); });
  std::vector<Eigen::Vector3d> pos;
  for (const auto& p : g.xy) pos.push_back({p.x(), p.y(), 0});
  std::vector<uint8_t> lip(pos.size(), 0);
  BorderFill f = fill_holes(pos, g.tris, lip);
  EXPECT_EQ(f.filled, 1);
  double area = 0;
  for (const Tri& t : f.triangles) area += signed_area(g.xy, t);
  EXPECT_NEAR(area, 2.0, 1e-9) << "got " << area << ", expected the 2 squares removed";
  std::vector<Tri> all = g.tris;
  all.insert(all.end(), f.triangles.begin(), f.triangles.end());
  EXPECT_EQ(edges_used_twice(all), 0);
  // The same hole ringed by lip vertices is the mouth: left open.
  for (int v : {2 + 2 * 7, 3 + 2 * 7, 4 + 2 * 7, 2 + 3 * 7, 3 + 3 * 7, 4 + 3 * 7})
    lip[size_t(v)] = 1;
  EXPECT_EQ(fill_holes(pos, g.tris, lip).filled, 0);
}

TEST(AvatarOutline, BadOptionsAreRefused) {
  std::string why;
  OutlineOptions o;
  EXPECT_TRUE(o.check(&why)) << why;
  o.max_depth_mm = -1;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("max_depth_mm"), std::string::npos) << why;
  o = {};
  o.min_depth_mm = o.max_depth_mm + 1;
  EXPECT_FALSE(o.check(&why));
  o = {};
  o.max_edges = 1;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("max_edges"), std::string::npos) << why;
}

}  // namespace
}  // namespace mother::render
