#include "sim/head_parts.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

namespace mother::sim::head {
namespace {

constexpr float kPi = 3.14159265358979f;

// Lat-long grid: ring angles from the +axis pole (radians), `segments` around; `shape(a, b)`
// gives the position for polar angle a and azimuth b. Poles are single vertices.
template <typename F>
Mesh lat_long(const std::vector<float>& rings, int segments, F shape) {
  Mesh m;
  const int nr = int(rings.size());
  for (int i = 0; i < nr; ++i) {
    const bool pole = i == 0 || i == nr - 1;
    for (int j = 0; j < (pole ? 1 : segments); ++j)
      m.positions.push_back(shape(rings[i], 2.f * kPi * j / segments));
  }
  auto idx = [&](int i, int j) {
    if (i == 0) return 0;
    if (i == nr - 1) return int(m.positions.size()) - 1;
    return 1 + (i - 1) * segments + (j % segments);
  };
  for (int i = 0; i + 1 < nr; ++i)
    for (int j = 0; j < segments; ++j) {
      int a = idx(i, j), b = idx(i, j + 1), c = idx(i + 1, j), d = idx(i + 1, j + 1);
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  // Remove the degenerate triangles at the poles.
  std::vector<Eigen::Vector3i> tris;
  for (auto& t : m.triangles)
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) tris.push_back(t);
  m.triangles = tris;
  return m;
}

// Orients the triangles so that the normal at vertex `probe` has a positive dot with `out`.
void orient(Mesh* m, int probe, const Eigen::Vector3f& out) {
  m->compute_normals();
  if (m->normals[probe].dot(out) < 0) {
    for (auto& t : m->triangles) std::swap(t[1], t[2]);
    m->compute_normals();
  }
}

void finish(Mesh* m, const Eigen::Vector3f& color, float specular) {
  m->colors.assign(m->positions.size(), color);
  m->uv.assign(m->positions.size(), Eigen::Vector2f::Zero());
  m->texture.assign(m->triangles.size(), -1);
  m->specular.assign(m->triangles.size(), specular);
}

std::vector<float> uniform_rings(int n, float a0, float a1) {
  std::vector<float> r(n);
  for (int i = 0; i < n; ++i) r[i] = a0 + (a1 - a0) * i / (n - 1);
  return r;
}

// One tooth: labial face at local x = 0 facing +x, incisal edge at z = 0, crown toward +z
// (upper) or -z (lower); thickness tapers from `thick` at the neck to `edge` at the edge.
Mesh make_tooth(float width, float height, float thick, float edge, bool upper) {
  auto f = [](float t) { return std::copysign(std::pow(std::fabs(t), 0.45f), t); };
  Mesh m = lat_long(uniform_rings(10, 0.f, kPi), 14, [&](float a, float b) {
    float dz = -std::cos(a), dx = std::sin(a) * std::cos(b), dy = std::sin(a) * std::sin(b);
    float zn = 0.5f * (f(dz) + 1.f);  // 0 at the edge, 1 at the neck
    float t = edge + (thick - edge) * std::pow(zn, 0.6f);
    float w = width * (0.8f + 0.2f * std::sin(kPi * std::min(zn * 1.4f, 1.f)));
    return Eigen::Vector3f(-0.5f * t + 0.5f * t * f(dx), 0.5f * w * f(dy),
                           (upper ? 1.f : -1.f) * zn * height);
  });
  orient(&m, 1, Eigen::Vector3f(0, 0, upper ? -1.f : 1.f));
  return m;
}

}  // namespace

Mesh make_mouth_cavity() {
  const float rim_x = 2.f, rx = 50.f, ry = 28.f, rz = 14.f, zc = -2.f;
  // Polar angle a from the rim (0) to the back apex (pi/2); the rim stays open.
  std::vector<float> rings = uniform_rings(14, 0.f, 0.5f * kPi);
  std::reverse(rings.begin(), rings.end());  // start at the apex (a single vertex)
  Mesh m;
  const int seg = 28;
  m.positions.push_back(Eigen::Vector3f(rim_x - rx, 0, zc));
  for (size_t i = 1; i < rings.size(); ++i)
    for (int j = 0; j < seg; ++j) {
      float a = rings[i], b = 2.f * kPi * j / seg;
      m.positions.push_back(Eigen::Vector3f(rim_x - rx * std::sin(a),
                                            ry * std::cos(a) * std::cos(b),
                                            zc + rz * std::cos(a) * std::sin(b)));
    }
  for (int j = 0; j < seg; ++j) m.triangles.push_back({0, 1 + j, 1 + (j + 1) % seg});
  for (size_t i = 1; i + 1 < rings.size(); ++i)
    for (int j = 0; j < seg; ++j) {
      int a = 1 + int(i - 1) * seg + j, b = 1 + int(i - 1) * seg + (j + 1) % seg;
      int c = a + seg, d = b + seg;
      m.triangles.push_back({a, c, d});
      m.triangles.push_back({a, d, b});
    }
  orient(&m, 0, Eigen::Vector3f(1, 0, 0));  // seen from inside: normals into the mouth
  finish(&m, Eigen::Vector3f(0.10f, 0.025f, 0.03f), 0.f);
  return m;
}

Mesh make_teeth(bool upper) {
  struct T {
    float y, width, height, edge_z;
  };
  // Upper: centrals, laterals, canines, premolars; lower ones narrower, behind (overjet).
  const T up[] = {{4.3f, 8.6f, 10.5f, 0.f},
                  {11.6f, 6.6f, 9.f, 0.8f},
                  {18.3f, 7.6f, 10.f, 0.4f},
                  {24.5f, 7.f, 8.f, 0.8f}};
  const T lo[] = {{2.8f, 5.4f, 9.f, 0.f},
                  {8.4f, 5.8f, 9.5f, 0.3f},
                  {14.2f, 6.8f, 11.f, 0.6f},
                  {20.5f, 7.f, 8.f, -0.3f}};
  const Eigen::Vector3f edge = upper ? Eigen::Vector3f::Zero() : lower_incisor_edge();
  const float labial_x = upper ? 1.0f : edge.x() + 0.7f;
  const float curv = upper ? 0.028f : 0.034f;
  Mesh all;
  for (int side = -1; side <= 1; side += 2)
    for (const T& t : upper ? up : lo) {
      Mesh tooth = upper ? make_tooth(t.width, t.height, 7.f, 1.4f, true)
                         : make_tooth(t.width, t.height, 6.f, 1.2f, false);
      const float y = side * t.y;
      const float psi = std::atan(2.f * curv * y);  // arch normal direction
      Eigen::Matrix3f R;
      R << std::cos(psi), -std::sin(psi), 0, std::sin(psi), std::cos(psi), 0, 0, 0, 1;
      // Slight proclination of the upper crowns (edge forward of the neck).
      const float tilt = upper ? -0.25f : 0.15f;
      Eigen::Matrix3f P;
      P << std::cos(tilt), 0, std::sin(tilt), 0, 1, 0, -std::sin(tilt), 0, std::cos(tilt);
      tooth.transform(R * P, Eigen::Vector3f(labial_x - curv * y * y, y, edge.z() + t.edge_z));
      all.append(tooth);
    }
  finish(&all, Eigen::Vector3f(0.86f, 0.83f, 0.74f), 0.5f);
  return all;
}

Mesh make_tongue() {
  const Eigen::Vector3f c(-29.f, 0.f, -7.5f), r(21.f, 17.f, 6.5f);
  Mesh m = lat_long(uniform_rings(14, 0.f, kPi), 24, [&](float a, float b) {
    // Pole toward +x (the tip), slightly flattened underneath.
    Eigen::Vector3f d(std::cos(a), std::sin(a) * std::cos(b), std::sin(a) * std::sin(b));
    if (d.z() < 0) d.z() *= 0.6f;
    return Eigen::Vector3f(c + d.cwiseProduct(r));
  });
  orient(&m, 0, Eigen::Vector3f(1, 0, 0));
  finish(&m, Eigen::Vector3f(0.62f, 0.20f, 0.21f), 0.3f);
  return m;
}

Mesh make_eye(const Eigen::Vector3f& centre, const Eigen::Vector3f& iris) {
  const float deg = kPi / 180.f, r = 12.f;
  std::vector<float> rings = {0.f,  6.f,  12.5f, 13.5f, 22.f,  29.f,  31.f,
                              45.f, 60.f, 80.f,  100.f, 125.f, 150.f, 180.f};
  for (auto& a : rings) a *= deg;
  Mesh m = lat_long(rings, 24, [&](float a, float b) {
    float rr = r + (a < 31.f * deg ? 0.6f * std::cos(a / (31.f * deg) * 0.5f * kPi) : 0.f);
    return Eigen::Vector3f(centre + rr * Eigen::Vector3f(std::cos(a), std::sin(a) * std::cos(b),
                                                         std::sin(a) * std::sin(b)));
  });
  orient(&m, 0, Eigen::Vector3f(1, 0, 0));
  finish(&m, Eigen::Vector3f(0.82f, 0.80f, 0.76f), 0.7f);
  for (size_t v = 0; v < m.positions.size(); ++v) {
    Eigen::Vector3f d = (m.positions[v] - centre).normalized();
    float ang = std::acos(std::clamp(d.x(), -1.f, 1.f)) / deg;
    if (ang < 13.f)
      m.colors[v] = Eigen::Vector3f(0.02f, 0.02f, 0.02f);
    else if (ang < 30.f)
      m.colors[v] = iris;
  }
  return m;
}

Mesh make_sphere(float radius, const Eigen::Vector3f& color, int rings, int segments) {
  Mesh m = lat_long(uniform_rings(rings, 0.f, kPi), segments, [&](float a, float b) {
    return Eigen::Vector3f(radius * std::sin(a) * std::cos(b), radius * std::sin(a) * std::sin(b),
                           radius * std::cos(a));
  });
  orient(&m, 0, Eigen::Vector3f(0, 0, 1));
  finish(&m, color, 0.5f);
  return m;
}

}  // namespace mother::sim::head
