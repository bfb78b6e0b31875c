// The software rasteriser: coverage, colour, depth order, perspective-correct uv, culling,
// near-plane clipping, and independence from how rows are split between threads.
#include "sim/raster.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>

namespace mother::sim {
namespace {

// A quad in the plane through `c` spanned by r (right) and d (down), facing d × r, with uv.
Mesh quad(const Eigen::Vector3f& c, const Eigen::Vector3f& r, const Eigen::Vector3f& d,
          const Eigen::Vector3f& rgb, bool flip = false) {
  Mesh m;
  m.positions = {c - r - d, c + r - d, c + r + d, c - r + d};
  const Eigen::Vector3f n = d.cross(r).normalized();
  m.normals.assign(4, n);
  m.colors.assign(4, rgb);
  m.uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  if (flip)
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
  else
    m.triangles = {{0, 2, 1}, {0, 3, 2}};
  m.texture = {-1, -1};
  m.specular = {0, 0};
  return m;
}

// Flat lighting: colour = albedo exactly.
Lighting flat() {
  Lighting l;
  l.ambient = 1;
  l.key.intensity = 0;
  l.fill.intensity = 0;
  return l;
}

RasterView view(int w = 200, int h = 160) {
  RasterView v;
  v.width = w;
  v.height = h;
  v.fx = v.fy = 200;
  v.cx = (w - 1) / 2.0;
  v.cy = (h - 1) / 2.0;
  return v;
}

struct Rendered {
  FrameBuffer fb;
  int covered(uint8_t id) const {
    int n = 0;
    for (uint8_t v : fb.id) n += v == id;
    return n;
  }
};

Rendered render(const std::vector<std::pair<Mesh, uint8_t>>& meshes, const RasterView& v,
                WorkerPool* pool, bool mirrored = false, int band = 1000) {
  RasterPass pass;
  pass.begin(v, Eigen::Matrix4d::Identity(), mirrored, Eigen::Vector3d::Zero(), flat(), pool);
  for (const auto& [m, id] : meshes) pass.add(m, Eigen::Matrix4d::Identity(), id);
  Rendered r;
  r.fb.resize(v.width, v.height);
  r.fb.clear_rows(0, v.height);
  for (int y = 0; y < v.height; y += band) pass.raster(&r.fb, y, std::min(v.height, y + band));
  return r;
}

const Eigen::Vector3f kR(1, 0, 0), kD(0, 1, 0);  // facing −z: toward the camera

TEST(Raster, QuadCoverageAndColour) {
  WorkerPool pool(2);
  // 40 mm half-size at 400 mm with f = 200: a 40x40 pixel square centred on the image.
  Mesh q = quad({0, 0, 400}, 40 * kR, 40 * kD, {0.2f, 0.5f, 0.8f});
  Rendered r = render({{q, 7}}, view(), &pool);
  EXPECT_NEAR(r.covered(7), 40 * 40, 2 * 40 + 4);
  const size_t c = size_t(80) * 200 + 100;
  EXPECT_EQ(r.fb.id[c], 7);
  // BGR order, exact albedo under flat light.
  EXPECT_NEAR(r.fb.color[3 * c + 0], 0.8f, 1e-5);
  EXPECT_NEAR(r.fb.color[3 * c + 1], 0.5f, 1e-5);
  EXPECT_NEAR(r.fb.color[3 * c + 2], 0.2f, 1e-5);
  EXPECT_NEAR(1.0 / r.fb.inv_z[c], 400, 1e-3);
  EXPECT_EQ(r.fb.id[0], 0);
}

TEST(Raster, NearerSurfaceWinsWhateverTheOrder) {
  WorkerPool pool(1);
  Mesh near = quad({0, 0, 300}, 20 * kR, 20 * kD, {1, 0, 0});
  Mesh far = quad({0, 0, 500}, 60 * kR, 60 * kD, {0, 1, 0});
  for (int order = 0; order < 2; ++order) {
    Rendered r = order ? render({{near, 1}, {far, 2}}, view(), &pool)
                       : render({{far, 2}, {near, 1}}, view(), &pool);
    EXPECT_EQ(r.fb.id[size_t(80) * 200 + 100], 1) << order;
    EXPECT_EQ(r.fb.id[size_t(80) * 200 + 100 + 18], 2) << order;
  }
}

TEST(Raster, PerspectiveCorrectTextureCoordinates) {
  WorkerPool pool(2);
  // A strongly slanted quad (depth 300 → 700 across x) with u encoded as red.
  Mesh m;
  m.positions = {{-100, -50, 300}, {100, -50, 700}, {100, 50, 700}, {-100, 50, 300}};
  m.normals.assign(4, Eigen::Vector3f(0, 0, -1));
  m.colors.assign(4, Eigen::Vector3f::Ones());
  m.uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}};
  m.specular = {0, 0};
  cv::Mat tex(4, 256, CV_32FC3);
  for (int x = 0; x < 256; ++x)
    for (int y = 0; y < 4; ++y) tex.at<cv::Vec3f>(y, x) = cv::Vec3f(0, 0, (x + 0.5f) / 256);
  m.textures = {tex};
  m.texture = {0, 0};
  const RasterView v = view();
  Rendered r = render({{m, 3}}, v, &pool);
  int checked = 0;
  for (int x = 0; x < v.width; x += 7) {
    const size_t p = size_t(80) * v.width + x;
    if (r.fb.id[p] != 3) continue;
    // Ray through pixel x meets the quad's plane at X = −100 + 200 u, Z = 300 + 400 u.
    const double a = (x - v.cx) / v.fx;  // X / Z
    const double u = (300 * a + 100) / (200 - 400 * a);
    if (u < 0.02 || u > 0.98) continue;
    EXPECT_NEAR(r.fb.color[3 * p + 2], u, 0.006) << "x=" << x;
    EXPECT_NEAR(1.0 / r.fb.inv_z[p], 300 + 400 * u, 0.5);
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(Raster, BackFacesAreCulledAndMirroringFlipsTheTest) {
  WorkerPool pool(1);
  Mesh front = quad({0, 0, 400}, 30 * kR, 30 * kD, {1, 1, 1});
  Mesh back = quad({0, 0, 400}, 30 * kR, 30 * kD, {1, 1, 1}, /*flip=*/true);
  EXPECT_GT(render({{front, 1}}, view(), &pool).covered(1), 500);
  EXPECT_EQ(render({{back, 1}}, view(), &pool).covered(1), 0);
  // In a mirrored pass the winding of every triangle is reversed by the reflection.
  EXPECT_EQ(render({{front, 1}}, view(), &pool, /*mirrored=*/true).covered(1), 0);
  EXPECT_GT(render({{back, 1}}, view(), &pool, true).covered(1), 500);
}

TEST(Raster, NearPlaneClipsInsteadOfWrapping) {
  WorkerPool pool(1);
  // A floor quad running from behind the camera to far ahead, below the eye.
  Mesh m;
  m.positions = {{-50, 40, -200}, {50, 40, -200}, {50, 40, 800}, {-50, 40, 800}};
  m.normals.assign(4, Eigen::Vector3f(0, -1, 0));
  m.colors.assign(4, Eigen::Vector3f::Ones());
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.specular = {0, 0};
  m.texture = {-1, -1};
  RasterView v = view();
  Rendered r = render({{m, 5}}, v, &pool);
  // Only the lower half of the image (y > cy) can see the floor; nothing above the horizon.
  int above = 0, below = 0;
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x)
      (y < v.cy ? above : below) += r.fb.id[size_t(y) * v.width + x] == 5;
  EXPECT_EQ(above, 0);
  EXPECT_GT(below, 1000);
  for (size_t i = 0; i < r.fb.inv_z.size(); ++i)
    if (r.fb.id[i] == 5) ASSERT_GE(1.0 / r.fb.inv_z[i], v.near_mm - 1e-3);
}

TEST(Raster, RowSplitDoesNotChangeAnyPixel) {
  WorkerPool pool2(2), pool1(1);
  Mesh a = quad({10, -5, 350}, 50 * kR, 35 * Eigen::Vector3f(0.2f, 1, 0.3f).normalized(),
                {0.3f, 0.6f, 0.9f});
  Mesh b = quad({-20, 10, 420}, 70 * Eigen::Vector3f(1, 0.1f, 0.4f).normalized(), 40 * kD,
                {0.9f, 0.4f, 0.1f});
  Rendered r1 = render({{a, 1}, {b, 2}}, view(), &pool1, false, 1000);
  Rendered r2 = render({{a, 1}, {b, 2}}, view(), &pool2, false, 7);
  EXPECT_EQ(r1.fb.id, r2.fb.id);
  EXPECT_EQ(r1.fb.inv_z, r2.fb.inv_z);
  EXPECT_EQ(r1.fb.color, r2.fb.color);
}

TEST(Raster, WorkerPoolRunsEveryTaskOnce) {
  WorkerPool pool(2);
  std::vector<std::atomic<int>> hits(1000);
  for (int rep = 0; rep < 20; ++rep) pool.run(1000, [&](int i) { hits[i].fetch_add(1); });
  for (auto& h : hits) EXPECT_EQ(h.load(), 20);
}

}  // namespace
}  // namespace mother::sim
