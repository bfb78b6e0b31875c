#include "sim/occluder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace mother::sim {
namespace {

// A capsule along +z from 0 to `len` of radius r (len 0: a sphere), scaled by (sx, sy) across.
Mesh capsule(float r, float len, float sx = 1, float sy = 1, int seg = 16, int rings = 12) {
  Mesh m;
  for (int i = 0; i <= rings; ++i) {
    const float th = float(M_PI) * i / rings;  // 0 at the top (+z)
    const float z = r * std::cos(th) + (i <= rings / 2 ? len : 0.f);
    const float rr = r * std::sin(th);
    for (int j = 0; j < seg; ++j) {
      const float ph = 2 * float(M_PI) * j / seg;
      m.positions.emplace_back(sx * rr * std::cos(ph), sy * rr * std::sin(ph), z);
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < seg; ++j) {
      const int a = i * seg + j, b = i * seg + (j + 1) % seg;
      const int c = a + seg, d = b + seg;
      m.triangles.push_back({a, c, d});
      m.triangles.push_back({a, d, b});
    }
  return m;
}

void place(Mesh* m, const Eigen::Vector3f& from, const Eigen::Vector3f& to) {
  const Eigen::Vector3f d = (to - from).normalized();
  const Eigen::Matrix3f R =
      Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), d).toRotationMatrix();
  m->transform(R, from);
}

}  // namespace

bool OccluderOptions::check(std::string* why) const {
  std::ostringstream e;
  if (first_frame < 0) e << "occluder.first_frame " << first_frame << " < 0; ";
  if (frames < 1 || frames > 10000) e << "occluder.frames " << frames << " not in 1..10000; ";
  if (!(distance_mm >= 10 && distance_mm <= 200))
    e << "occluder.distance_mm " << distance_mm << " not in 10..200; ";
  for (float c : skin)
    if (!(c >= 0 && c <= 1)) e << "occluder.skin " << c << " not in 0..1; ";
  if (e.tellp() == 0) return true;
  if (why) *why = e.str().substr(0, e.str().size() - 2);
  return false;
}

Mesh build_hand_mesh(const OccluderOptions& o) {
  // Hand frame: palm centred at the origin in the y–z plane (x: its normal, ~14 mm thick),
  // fingers along +z, forearm along −z.
  Mesh hand = capsule(1.f, 0.f, 14.f, 42.f);
  hand.transform((Eigen::Matrix3f() << 1, 0, 0, 0, 1, 0, 0, 0, 48).finished(),
                 Eigen::Vector3f::Zero());
  // The ellipsoid (14, 42, 48): scale z after building a unit-height sphere.
  const float fy[4] = {-28, -9.5f, 9.5f, 28}, fl[4] = {58, 72, 76, 66};
  for (int k = 0; k < 4; ++k) {
    Mesh f = capsule(8.5f, fl[k]);
    place(&f, Eigen::Vector3f(0, fy[k], 38), Eigen::Vector3f(0, fy[k] * 1.08f, 38 + fl[k]));
    hand.append(f);
  }
  Mesh thumb = capsule(10.f, 50.f);
  place(&thumb, Eigen::Vector3f(-4, -36, -18), Eigen::Vector3f(-14, -72, 22));
  hand.append(thumb);
  // The forearm leaves the wrist backward and 55° down (hand −y is head −z): an arm raised
  // toward the mouth, not held level across the face.
  Mesh arm = capsule(26.f, 220.f, 1.f, 1.15f);
  const Eigen::Vector3f dir(0, -std::sin(0.96f), -std::cos(0.96f));
  place(&arm, Eigen::Vector3f(0, 0, -42), Eigen::Vector3f(0, 0, -42) + 220 * dir);
  hand.append(arm);
  hand.colors.assign(hand.positions.size(), Eigen::Vector3f(o.skin[0], o.skin[1], o.skin[2]));
  hand.texture.assign(hand.triangles.size(), -1);
  hand.specular.assign(hand.triangles.size(), 0.08f);
  hand.textures.clear();
  hand.uv.clear();
  hand.compute_normals();
  return hand;
}

bool hand_pose(const OccluderOptions& o, double index, Eigen::Matrix4d* head_from_hand) {
  if (!o.enabled || index < o.first_frame - 0.5 || index > o.first_frame + o.frames - 0.5)
    return false;
  double s = o.frames > 1 ? (index - o.first_frame) / (o.frames - 1) : 0.5;
  s = std::clamp(s, 0.0, 1.0);
  s = s * s * (3 - 2 * s);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  // Columns: hand x → head x, hand y → head z, hand z (fingers) → head −y.
  m.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  m.topRightCorner<3, 1>() = Eigen::Vector3d(12 + o.distance_mm, 220 - 340 * s, -12);
  *head_from_hand = m;
  return true;
}

}  // namespace mother::sim
