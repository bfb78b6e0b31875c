#include "render/parts.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace mother::render {
namespace {

constexpr float kMaxHalfWidth = 26, kCurv = 0.03f, kToothMm = 10, kGumMm = 3;
// The cup: its walls run nearly straight back from the lips (shrinking only to kRingShrink over
// kRingBack) so that, seen through the opening, they never hide the teeth or the tongue, which
// lie 5–35 mm behind the lips.
constexpr float kRimBack = 1.5f, kRingBack = 24, kRingShrink = 0.9f, kApexBack = 45;
constexpr int kToothRows = 2;  // rows of quads: tooth, gum
// Tongue: a low dome on the jaw's floor behind the lower incisors (rigid with the jaw), from
// kTongueFront to kTongueBack mm behind LT, its top kTongueDrop mm below LT's edge at the tip,
// rising by kTongueRise toward the back; kTongueU × kTongueV quads.
constexpr float kTongueFront = 2.5f, kTongueBack = 34, kTongueDrop = 1.5f, kTongueRise = 5;
constexpr int kTongueU = 6, kTongueV = 8;

// The tongue's surface (triangles appended to `part`, soft-tissue coloured).
void make_tongue(const Eigen::Vector3f& lt, float half, Part* part) {
  const int first = int(part->vertices.size());
  for (int i = 0; i <= kTongueU; ++i)
    for (int j = 0; j <= kTongueV; ++j) {
      const float u = float(i) / kTongueU, v = -1 + 2 * float(j) / kTongueV;
      const float w = half * (0.55f + 0.3f * std::sqrt(u));  // wider toward the back
      part->vertices.emplace_back(
          lt.x() - kTongueFront - (kTongueBack - kTongueFront) * u, lt.y() + v * w,
          lt.z() - kTongueDrop + kTongueRise * std::sqrt(u) * (1 - v * v) - 2.5f * v * v);
    }
  for (int i = 0; i < kTongueU; ++i)
    for (int j = 0; j < kTongueV; ++j) {
      const int a = first + i * (kTongueV + 1) + j, b = a + 1, c = a + kTongueV + 1, d = c + 1;
      part->triangles.push_back({a, b, d});
      part->triangles.push_back({a, d, c});
      part->triangle_bgr.push_back(default_gums_bgr());
      part->triangle_bgr.push_back(default_gums_bgr());
    }
}

// A band along the arch parabola; `dir` = +1 grows up (upper arch), −1 down (lower arch).
void make_arch(const Eigen::Vector3f& edge, float dir, float kHalfWidth, Part* part) {
  const int S = MouthParts::kArchSegments;
  const float heights[kToothRows + 1] = {0, kToothMm, kToothMm + kGumMm};
  for (int r = 0; r <= kToothRows; ++r)
    for (int s = 0; s <= S; ++s) {
      const float y = -kHalfWidth + 2 * kHalfWidth * float(s) / S;
      // The gums sit a little behind the crowns' labial face.
      const float back = r == kToothRows ? 0.8f : 0.f;
      part->vertices.emplace_back(edge.x() - kCurv * y * y - back, edge.y() + y,
                                  edge.z() + dir * heights[r]);
    }
  for (int r = 0; r < kToothRows; ++r)
    for (int s = 0; s < S; ++s) {
      const int a = r * (S + 1) + s, b = a + 1, c = a + S + 1, d = c + 1;
      part->triangles.push_back({a, b, d});
      part->triangles.push_back({a, d, c});
      const Eigen::Vector3f col = r == 0 ? default_teeth_bgr() : default_gums_bgr();
      part->triangle_bgr.push_back(col);
      part->triangle_bgr.push_back(col);
    }
}

}  // namespace

Eigen::Vector3f default_teeth_bgr() { return {175, 200, 212}; }
Eigen::Vector3f default_gums_bgr() { return {105, 110, 175}; }
Eigen::Vector3f default_mouth_bgr() { return {14, 12, 36}; }

MouthParts MouthParts::build(const model::FaceModel& model, const FaceMesh& mesh) {
  MouthParts parts;
  parts.upper_teeth.name = "upper_teeth";
  parts.lower_teeth.name = "lower_teeth";
  parts.inner_mouth.name = "inner_mouth";
  const Eigen::VectorXd mean = model.mean;
  const Eigen::Vector3f ut = mean.segment<3>(3 * model::kUT).cast<float>();
  Eigen::Vector3f lt = model.jaw.lt_rest.cast<float>();
  if (!lt.allFinite() || lt.isZero()) lt = mean.segment<3>(3 * model::kLT).cast<float>();
  // The arches stop inside the mouth corners: the bead mesh has no skin over the speaker's
  // right cheek, so teeth beyond the corners would show through where the face is.
  const float corners =
      float(std::abs(mean[3 * model::kFirstLip + 1] - mean[3 * (model::kFirstLip + 1) + 1]));
  const float half = std::clamp(0.4f * corners, 8.f, kMaxHalfWidth);
  make_arch(ut + Eigen::Vector3f(1.0f, 0, 0), +1, half, &parts.upper_teeth);
  make_arch(lt + Eigen::Vector3f(0.7f, 0, 0), -1, half, &parts.lower_teeth);
  make_tongue(lt, half, &parts.lower_teeth);
  parts.lower_rest = parts.lower_teeth.vertices;

  // Inner contour: last row of each lip's quads (see model/mesh.cpp: quads are lip-major,
  // then column, then row, with corners (c, r), (c+1, r), (c+1, r+1), (c, r+1)).
  const int C = model.topology.lip_cols, R = model.topology.lip_rows;
  auto inner = [&](int l, int c) {  // vertex at column c (0..C) of lip l's inner contour
    if (c < C) return model.topology.quads[size_t((l * C + c) * R + R - 1)][3];
    return model.topology.quads[size_t((l * C + C - 1) * R + R - 1)][2];
  };
  for (int c = 0; c <= C; ++c) parts.inner_loop.push_back(inner(0, c));
  for (int c = C - 1; c >= 1; --c) parts.inner_loop.push_back(inner(1, c));
  const int n = int(parts.inner_loop.size());
  Part& m = parts.inner_mouth;
  m.vertices.assign(size_t(2 * n + 1), Eigen::Vector3f::Zero());
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.push_back({i, j, n + j});
    m.triangles.push_back({i, n + j, n + i});
    m.triangles.push_back({n + i, n + j, 2 * n});
  }
  m.triangle_bgr.assign(m.triangles.size(), default_mouth_bgr());
  std::vector<Eigen::Vector3f> v;
  mesh.vertices(model::Params::Zero(), &v);
  parts.pose(model, model::Params::Zero(), v);
  return parts;
}

void MouthParts::pose(const model::FaceModel& model, const model::Params& p,
                      const std::vector<Eigen::Vector3f>& face) {
  const Eigen::Matrix4f jaw = model.jaw.head_from_rest(p).cast<float>();
  const Eigen::Matrix3f R = jaw.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = jaw.topRightCorner<3, 1>();
  for (size_t i = 0; i < lower_rest.size(); ++i) lower_teeth.vertices[i] = R * lower_rest[i] + t;
  const int n = int(inner_loop.size());
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  for (int i = 0; i < n; ++i) c += face[size_t(inner_loop[size_t(i)])];
  c /= float(n);
  const Eigen::Vector3f back(1, 0, 0);
  std::vector<Eigen::Vector3f>& v = inner_mouth.vertices;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f rim = face[size_t(inner_loop[size_t(i)])] - kRimBack * back;
    v[size_t(i)] = rim;
    v[size_t(n + i)] = c + kRingShrink * (rim - c) - kRingBack * back;
  }
  v[size_t(2 * n)] = c - kApexBack * back;
}

void MouthParts::set_colours(const Eigen::Vector3f& teeth, const Eigen::Vector3f& gums,
                             const Eigen::Vector3f& mouth) {
  for (Part* part : {&upper_teeth, &lower_teeth})
    for (size_t t = 0; t < part->triangles.size(); ++t)
      part->triangle_bgr[t] = (t / (2 * kArchSegments)) == 0 ? teeth : gums;
  inner_mouth.triangle_bgr.assign(inner_mouth.triangles.size(), mouth);
}

int MouthParts::triangle_count() const {
  return int(upper_teeth.triangles.size() + lower_teeth.triangles.size() +
             inner_mouth.triangles.size());
}

}  // namespace mother::render
