#include "sim/lips.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "sim/head_shape.hpp"

namespace mother::sim::head {
namespace {

constexpr int kCp = 8;  // control points round a cross-section
constexpr int kSub = kLipRing / kCp;
// Mid-sagittal cross-sections (x, z), clockwise for the upper lip: vermilion border, anterior,
// roll, contact, inner, mucosa, then two points hidden inside the skin.
constexpr float kUpper[kCp][2] = {{11.0f, 9.0f}, {13.0f, 5.0f}, {11.8f, 1.8f}, {8.8f, 0.1f},
                                  {5.5f, 1.0f},  {3.0f, 4.0f},  {3.5f, 9.5f},  {7.0f, 11.5f}};
constexpr float kLower[kCp][2] = {{9.5f, -10.0f}, {12.0f, -5.5f}, {11.3f, -2.0f}, {8.8f, -0.1f},
                                  {5.5f, -1.2f},  {2.5f, -4.0f},  {3.0f, -9.5f},  {6.5f, -12.0f}};
// Per control point: protrusion eversion, share of the closing motion, share of lip raising.
constexpr float kEvert[kCp] = {0.95f, 1.15f, 1.1f, 1.0f, 0.85f, 0.8f, 0.75f, 0.85f};
constexpr float kClose[kCp] = {0.3f, 0.8f, 0.95f, 1.0f, 0.95f, 0.7f, 0.2f, 0.15f};
constexpr float kRaise[kCp] = {0.6f, 0.9f, 1.0f, 1.0f, 1.0f, 0.9f, 0.4f, 0.3f};

float ring_value(const float (&table)[kCp], int k) {
  const int i = k / kSub;
  const float f = float(k % kSub) / kSub;
  return table[i] + f * (table[(i + 1) % kCp] - table[i]);
}

Eigen::Vector2f catmull_rom(const Eigen::Vector2f& p0, const Eigen::Vector2f& p1,
                            const Eigen::Vector2f& p2, const Eigen::Vector2f& p3, float t) {
  float t2 = t * t, t3 = t2 * t;
  return 0.5f * ((2.f * p1) + (-p0 + p2) * t + (2.f * p0 - 5.f * p1 + 4.f * p2 - p3) * t2 +
                 (-p0 + 3.f * p1 - 3.f * p2 + p3) * t3);
}

}  // namespace

Lips build_lips(bool makeup, const SpeakerParams& sp) {
  Lips lips;
  Mesh& m = lips.mesh;
  const Eigen::Vector3f blue = sp.lip_rgb, natural = sp.natural_lip_rgb,
                        mucosa(0.45f, 0.13f, 0.15f);
  // Natural lips: the vermilion border is a soft, low-contrast edge, as on real faces: the
  // border ring is mostly the skin's colour, a little lighter (the "white roll" of the
  // vermilion border), and the lip colour takes over by the anterior ring (k = 3), ~3 mm in.
  // Make-up is painted to the border: a sharp edge (the paper's, and what lip measurement uses).
  const Eigen::Vector3f roll = (1.08f * sp.skin_rgb.cast<float>()).cwiseMin(1.f);
  auto natural_at = [&](int k) {
    const float w = k == 0 ? 0.25f : k == 1 ? 0.55f : k == 2 ? 0.85f : k >= 22 ? 0.1f : 1.f;
    return Eigen::Vector3f(roll + w * (natural - roll));
  };
  for (int lower = 0; lower < 2; ++lower) {
    const auto& cps = lower ? kLower : kUpper;
    for (int col = 0; col < kLipCols; ++col) {
      const float s = Lips::column_s(col), as = std::fabs(s), y = s * kMouthHalfWidth;
      const float tz = std::pow(std::max(0.f, 1.f - std::pow(as, 2.2f)), 0.6f);
      const float tx = 0.35f + 0.65f * std::sqrt(std::max(0.f, 1.f - s * s));
      const Eigen::Vector2f centre(kLipContactX - y * y / (2.f * kLipArchRadius), 0.f);
      Eigen::Vector2f p[kCp];
      for (int i = 0; i < kCp; ++i) {
        Eigen::Vector2f d(cps[i][0] - kLipContactX, cps[i][1]);
        if (!lower && i == 0)  // cupid's bow
          d.y() += sp.cupid_bow * 1.3f * bump(((as - 0.17f) / 0.14f) * ((as - 0.17f) / 0.14f));
        p[i] = centre + Eigen::Vector2f(d.x() * tx, d.y() * tz);
      }
      for (int k = 0; k < kLipRing; ++k) {
        const int i = k / kSub;
        Eigen::Vector2f q = catmull_rom(p[(i + kCp - 1) % kCp], p[i], p[(i + 1) % kCp],
                                        p[(i + 2) % kCp], float(k % kSub) / kSub);
        const Eigen::Vector3f rest(q.x(), y, q.y());
        m.positions.push_back(rest);
        const bool vermilion = k <= 13 || k >= 22;
        m.colors.push_back(vermilion ? (makeup ? blue : natural_at(k)) : mucosa);
        FaceWeights w = skin_face_weights(rest);
        w.prot *= ring_value(kEvert, k);
        const float corner = smoothstep(0.5f, 1.f, as);
        w.jaw = lower ? 1.f - 0.5f * corner : 0.5f * corner;
        const float raise = ring_value(kRaise, k) * (1.f - s * s);
        w.upper = lower ? 0.f : raise;
        w.lower = lower ? raise : 0.f;
        lips.weights.push_back(w);
        lips.closure.push_back(ring_value(kClose, k) * (1.f - s * s * s * s));
      }
    }
    // Triangles between neighbouring columns, oriented outward (checked on the anterior line).
    const size_t first = m.triangles.size();
    for (int col = 0; col + 1 < kLipCols; ++col)
      for (int k = 0; k < kLipRing; ++k) {
        int a = Lips::index(lower, col, k), b = Lips::index(lower, col, (k + 1) % kLipRing);
        int c = Lips::index(lower, col + 1, k), d = Lips::index(lower, col + 1, (k + 1) % kLipRing);
        m.triangles.push_back({a, c, d});
        m.triangles.push_back({a, d, b});
      }
    const Eigen::Vector3i& t = m.triangles[first + 2 * (kLipRing * (kLipCols / 2) + kLipAnterior)];
    Eigen::Vector3f nrm =
        (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
    if (nrm.x() < 0)
      for (size_t i = first; i < m.triangles.size(); ++i)
        std::swap(m.triangles[i][1], m.triangles[i][2]);
  }
  m.uv.assign(m.positions.size(), Eigen::Vector2f::Zero());
  m.texture.assign(m.triangles.size(), -1);
  m.specular.assign(m.triangles.size(), 0.35f);
  m.compute_normals();

  // L01..L30 (layout documented in sim/speaker.cpp).
  int n = 0;
  auto put = [&](bool lower, int col, int k) { lips.truth[n++] = Lips::index(lower, col, k); };
  put(false, 0, kLipContact);
  put(false, kLipCols - 1, kLipContact);
  for (int col : {5, 10, 15, 20, 25, 30, 35}) put(false, col, kLipBorder);
  for (int col : {8, 14, 20, 26, 32}) put(true, col, kLipBorder);
  for (int col : {8, 14, 20, 26, 32}) put(false, col, kLipContact);
  for (int col : {8, 14, 20, 26, 32}) put(true, col, kLipContact);
  for (int col : {12, 20, 28}) put(false, col, kLipAnterior);
  for (int col : {12, 20, 28}) put(true, col, kLipAnterior);
  return lips;
}

void pose_lips(const Lips& lips, const Articulators& a, const JawPose& jaw, Eigen::Vector3f* out) {
  const auto& rest = lips.mesh.positions;
  for (size_t v = 0; v < rest.size(); ++v)
    out[v] = apply_jaw(apply_mouth(rest[v], lips.weights[v], a), lips.weights[v].jaw, jaw);

  const float cl = std::clamp(a.lip_closure, 0.f, 1.f);
  for (int col = 0; col < kLipCols; ++col) {
    const float s = Lips::column_s(col), colw = 1.f - s * s;
    Eigen::Vector3f* up = out + Lips::index(false, col, 0);
    Eigen::Vector3f* lo = out + Lips::index(true, col, 0);
    const float* cw_up = lips.closure.data() + Lips::index(false, col, 0);
    const float* cw_lo = lips.closure.data() + Lips::index(true, col, 0);
    if (cl > 0.f) {
      // Closing effort: the lips stretch toward each other (the lower one does most of the
      // work) and, once touching, press: 1.5 mm of extra squeeze at full effort. They can
      // bridge at most 16 mm (jaw ~11 degrees).
      const Eigen::Vector3f U = up[kLipContact], L = lo[kLipContact];
      const float gap = std::max(0.f, U.z() - L.z());
      const float dz = std::min(cl * gap, 16.f) + 1.5f * cl * colw;
      const float dx = cl * (U.x() - L.x());
      for (int k = 0; k < kLipRing; ++k) {
        up[k].z() -= 0.38f * dz * cw_up[k];
        up[k].x() -= 0.38f * dx * cw_up[k];
        lo[k].z() += 0.62f * dz * cw_lo[k];
        lo[k].x() += 0.62f * dx * cw_lo[k];
      }
    }
    // Compression: where the lips would interpenetrate they are flattened against a shared
    // contact line, and the squeezed tissue bulges forward.
    const float zu = up[kLipContact].z(), zl = lo[kLipContact].z();
    if (zl > zu) {
      const float zc = 0.5f * (zu + zl);
      for (int k = 0; k < kLipRing; ++k) {
        if (up[k].z() < zc) {
          up[k].x() += 0.35f * (zc - up[k].z());
          up[k].z() = zc;
        }
        if (lo[k].z() > zc) {
          lo[k].x() += 0.35f * (lo[k].z() - zc);
          lo[k].z() = zc;
        }
      }
    }
  }
}

}  // namespace mother::sim::head
