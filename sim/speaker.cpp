// The virtual speaker: assembles the head (sim/head_shape, sim/lips, sim/head_parts) and poses
// it from the articulators (sim/head_deform).
//
// Truth points (head frame, mm), for the base speaker (id 0, 32 beads); other speakers and
// bead counts draw their sites (sim/speaker_beads.hpp) with the same naming and order:
//   B01..B32  bead *centres*: the skin point the bead is glued to plus one bead radius along the
//             posed skin normal (what a camera sees as the blob centre, up to shading).
//             B01..B10 are rigid with the skull (forehead, nose bridge/side/tip, zygoma,
//             temple, infraorbital rim): no articulator moves them, and they are not coplanar.
//             B11..B32 move with the lips, jaw, cheeks and larynx.
//             All beads are on the speaker's LEFT (+y), the side our default rig's mirror sees
//             (the mirror stands on the image right); the paper glued them on the speaker's
//             right because its mirror stood there. B02, B06, B18 sit near the midline, seen in
//             both views.
//   L01..L30  lip surface points after Revéret & Benoit (1998), s = -1 speaker's right corner
//             .. +1 left corner (s = y / 25 mm at rest):
//             L01, L02       right and left mouth corners
//             L03..L09       upper outer contour (vermilion border), s = -.75 -.5 -.25 0 .25 .5 .75
//             L10..L14       lower outer contour,                    s = -.6 -.3 0 .3 .6
//             L15..L19       upper inner contour (contact edge),     s = -.6 -.3 0 .3 .6
//             L20..L24       lower inner contour (contact edge),     s = -.6 -.3 0 .3 .6
//             L25..L27       upper lip most anterior line,           s = -.4 0 .4
//             L28..L30       lower lip most anterior line,           s = -.4 0 .4
//             Lip aperture = |L17 - L22|.
//   UT        upper incisors' edge midpoint = the origin, always.
//   LT        lower incisors' edge midpoint, carried by the jaw.
#include "sim/speaker.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sim/head_deform.hpp"
#include "sim/head_parts.hpp"
#include "sim/head_shape.hpp"
#include "sim/lips.hpp"
#include "sim/speaker_beads.hpp"
#include "sim/speaker_params.hpp"

namespace mother::sim {
namespace {

constexpr float kDeg = 3.14159265358979f / 180.f;
constexpr int kBeads = 32, kRigidBeads = 10;  // the base speaker's fixed sites
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
inline float sq_(float t) { return t * t; }

// Bead sites: x = NaN means "on the front of the face at (y, z)"; otherwise the nearest skin
// vertex to (x, y, z).
constexpr float kBeadSites[kBeads][3] = {
    {kNaN, 24, 108}, {kNaN, 4, 96},   {kNaN, 46, 98},  {-24, 64, 72},   {kNaN, 4, 62},
    {kNaN, 0, 30},   {kNaN, 9, 42},   {kNaN, 48, 44},  {-30, 62, 38},   {kNaN, 36, 40},
    {kNaN, 7, 14},   {kNaN, 17, 12},  {kNaN, 33, 2},   {kNaN, 44, 14},  {kNaN, 47, -6},
    {kNaN, 36, 22},  {kNaN, 27, -13}, {kNaN, 0, -29},  {kNaN, 14, -25}, {kNaN, 6, -16},
    {kNaN, 10, -40}, {-20, 45, -28},  {-45, 52, -18},  {-68, 54, -8},   {kNaN, 4, -62},
    {-55, 38, -66},  {-22, 15, -49},  {kNaN, 12, -13}, {kNaN, 22, 18},  {kNaN, 38, -9},
    {kNaN, 50, 14},  {kNaN, 22, -33},
};

void accumulate_normals(Mesh* m, size_t tri_end, size_t vert_end) {
  auto& N = m->normals;
  const auto& P = m->positions;
  std::fill(N.begin(), N.begin() + vert_end, Eigen::Vector3f::Zero());
  for (size_t i = 0; i < tri_end; ++i) {
    const Eigen::Vector3i& t = m->triangles[i];
    const Eigen::Vector3f n = (P[t[1]] - P[t[0]]).cross(P[t[2]] - P[t[0]]);
    N[t[0]] += n;
    N[t[1]] += n;
    N[t[2]] += n;
  }
  for (size_t v = 0; v < vert_end; ++v) {
    float len = N[v].norm();
    N[v] = len > 0 ? Eigen::Vector3f(N[v] / len) : Eigen::Vector3f(1, 0, 0);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
const std::vector<std::string>& Articulators::names() {
  static const std::vector<std::string> n = {
      "jaw_rotation_deg",   "jaw_forward_mm", "lip_protrusion_mm",
      "lip_spread",         "lip_closure",    "lower_lip_raise_mm",
      "upper_lip_raise_mm", "larynx_mm",      "asymmetry",
      "cheek_puff",         "blink"};
  return n;
}

std::vector<float> Articulators::values() const {
  return {jaw_rotation_deg,   jaw_forward_mm, lip_protrusion_mm,
          lip_spread,         lip_closure,    lower_lip_raise_mm,
          upper_lip_raise_mm, larynx_mm,      asymmetry,
          cheek_puff,         blink};
}

std::map<std::string, float> Articulators::to_map() const {
  std::map<std::string, float> m;
  const auto v = values();
  for (size_t i = 0; i < v.size(); ++i) m[names()[i]] = v[i];
  return m;
}

Articulators Articulators::lerp(const Articulators& a, const Articulators& b, float s) {
  auto l = [s](float x, float y) { return x + s * (y - x); };
  Articulators r;
  r.jaw_rotation_deg = l(a.jaw_rotation_deg, b.jaw_rotation_deg);
  r.jaw_forward_mm = l(a.jaw_forward_mm, b.jaw_forward_mm);
  r.lip_protrusion_mm = l(a.lip_protrusion_mm, b.lip_protrusion_mm);
  r.lip_spread = l(a.lip_spread, b.lip_spread);
  r.lip_closure = l(a.lip_closure, b.lip_closure);
  r.lower_lip_raise_mm = l(a.lower_lip_raise_mm, b.lower_lip_raise_mm);
  r.upper_lip_raise_mm = l(a.upper_lip_raise_mm, b.upper_lip_raise_mm);
  r.larynx_mm = l(a.larynx_mm, b.larynx_mm);
  r.asymmetry = l(a.asymmetry, b.asymmetry);
  r.cheek_puff = l(a.cheek_puff, b.cheek_puff);
  r.blink = l(a.blink, b.blink);
  return r;
}

bool SpeakerOptions::check(std::string* why) const {
  auto bad = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(bead_diameter_mm >= 2.f && bead_diameter_mm <= 5.f))
    return bad("bead_diameter_mm must be in [2, 5]");
  if (texture_size < 256 || texture_size > 4096) return bad("texture_size must be in [256, 4096]");
  if (!(wrinkle_strength >= 0.f && wrinkle_strength <= 2.f))
    return bad("wrinkle_strength must be in [0, 2]");
  if (id < 0) return bad("id must be >= 0 (got " + std::to_string(id) + ")");
  if (beads_count < kMinBeads || beads_count > kMaxBeads)
    return bad("beads_count must be in [" + std::to_string(kMinBeads) + ", " +
               std::to_string(kMaxBeads) + "] (got " + std::to_string(beads_count) + ")");
  return true;
}

std::vector<std::string> Speaker::point_names(int beads) {
  std::vector<std::string> n;
  char buf[16];
  for (int i = 1; i <= beads; ++i) std::snprintf(buf, sizeof buf, "B%02d", i), n.push_back(buf);
  for (int i = 1; i <= kLipPoints; ++i)
    std::snprintf(buf, sizeof buf, "L%02d", i), n.push_back(buf);
  n.push_back("UT");
  n.push_back("LT");
  return n;
}

const std::vector<std::string>& Speaker::point_names() {
  static const std::vector<std::string> names = point_names(kBeads);
  return names;
}

const std::vector<bool>& Speaker::rigid_points() {
  static const std::vector<bool> r = [] {
    std::vector<bool> v(kPointCount, false);
    for (int i = 0; i < kRigidBeads; ++i) v[i] = true;
    return v;
  }();
  return r;
}

// ---------------------------------------------------------------------------------------------
struct Speaker::Impl {
  SpeakerOptions opt;
  SpeakerParams params;
  int beads = kBeads;
  std::vector<std::string> names;
  std::vector<bool> rigid;
  Mesh rest;  // the base head's rest positions (the warp applies after posing)
  size_t skin_end = 0, lips_begin = 0, lips_end = 0, cavity_begin = 0, cavity_end = 0;
  size_t jaw_parts_begin = 0, jaw_parts_end = 0;  // lower teeth + tongue
  size_t beads_begin = 0, tri_beads_begin = 0;
  head::Lips lips;
  std::vector<head::FaceWeights> skin_w;
  std::vector<uint8_t> skin_moves;
  std::vector<Eigen::Vector3f> skin_normal;  // rest normals
  struct Wrinkle {
    int v;
    float groove, bulge, dark;
  };
  std::vector<Wrinkle> wrinkle;
  struct Weighted {
    int v;
    float w;
  };
  std::vector<Weighted> puff, larynx;
  struct Lid {
    int v, eye;
    float shift;
  };
  std::vector<Lid> lids;
  Eigen::Vector3f eye_centre[2];
  std::vector<float> cavity_jaw;
  std::vector<int> bead_vertex;
  Mesh bead;           // template sphere at the origin
  head::JawPose jaw0;  // the speaker's condyle (angle and translation 0)
  // Speaker warp, linearised at each rest vertex (sim/speaker_params.hpp): posed x becomes
  // warp_rest + warp_jac (x - rest). Empty for the base speaker.
  std::vector<Eigen::Vector3f> warp_rest;
  std::vector<Eigen::Matrix3f> warp_jac;
  Eigen::Vector3f lt_rest, lt_warp;  // lower incisors' edge: base rest, warped rest
  Eigen::Matrix3f lt_jac;
};

namespace {

// Skin facts the bead layout needs, from the rest skin and its motion weights.
head::BeadSkin bead_skin(const Speaker::Impl& m, const head::Skin& skin,
                         const std::vector<int>& valence, const std::vector<float>& mobility,
                         const std::vector<uint8_t>& still) {
  head::BeadSkin in;
  const size_t n = m.skin_end;
  in.base.assign(m.rest.positions.begin(), m.rest.positions.begin() + n);
  in.normal.assign(m.skin_normal.begin(), m.skin_normal.begin() + n);
  // Where a bead's centre would be at rest: the warped skin point + one radius along the warped
  // normal (J^-T n): spacing is what the camera sees, and creases bring centres together.
  const float r = 0.5f * m.opt.bead_diameter_mm;
  in.speaker.resize(n);
  for (size_t v = 0; v < n; ++v) {
    if (m.warp_rest.empty()) {
      in.speaker[v] = in.base[v] + r * in.normal[v];
    } else {
      const Eigen::Vector3f nv = m.warp_jac[v].inverse().transpose() * in.normal[v];
      in.speaker[v] = m.warp_rest[v] + r * nv.normalized();
    }
  }
  in.cos_theta = skin.cos_theta;
  in.valence = valence;
  in.mobility = mobility;
  // Rigid: the vertex and every vertex sharing a triangle with it never move.
  in.rigid_ok.assign(n, 1);
  for (const auto& t : m.rest.triangles) {
    if (size_t(t[0]) >= n || size_t(t[1]) >= n || size_t(t[2]) >= n) continue;
    if (still[t[0]] && still[t[1]] && still[t[2]]) continue;
    for (int k = 0; k < 3; ++k) in.rigid_ok[t[k]] = 0;
  }
  // Distance (speaker rest) to the lips' vermilion (make-up) vertices.
  std::vector<Eigen::Vector3f> lip;
  for (int k = 0; k < head::kLipCols * head::kLipRing * 2; ++k) {
    const int ring = k % head::kLipRing;
    if (ring <= 13 || ring >= 22) {
      const size_t v = m.lips_begin + size_t(k);
      lip.push_back(m.warp_rest.empty() ? m.rest.positions[v] : m.warp_rest[v]);
    }
  }
  in.lip_distance.assign(n, 1e9f);
  for (size_t v = 0; v < n; ++v) {
    if (std::fabs(in.base[v].z()) > 45.f || in.base[v].x() < -40.f) continue;
    float best = 1e18f;
    for (const auto& q : lip) best = std::min(best, (q - in.speaker[v]).squaredNorm());
    in.lip_distance[v] = std::sqrt(best);
  }
  in.hairline_mm = m.params.hairline_mm;
  in.nose_width = m.params.nose_width;
  return in;
}

}  // namespace

Speaker::Speaker(const SpeakerOptions& options) : impl_(new Impl) {
  Impl& m = *impl_;
  m.opt = options;  // expected to pass options.check(); clamped here so a bad one cannot crash
  m.opt.texture_size = std::clamp(options.texture_size, 256, 4096);
  m.opt.bead_diameter_mm = std::clamp(options.bead_diameter_mm, 2.f, 5.f);
  m.opt.wrinkle_strength = std::clamp(options.wrinkle_strength, 0.f, 2.f);
  m.opt.beads_count = std::clamp(options.beads_count, kMinBeads, kMaxBeads);
  m.beads = m.opt.beads_count;
  m.params = SpeakerParams::draw(options.id);
  auto sq = [](float t) { return t * t; };
  head::Skin skin = head::build_skin(options, m.params);
  m.eye_centre[0] = skin.eye_centre[0];
  m.eye_centre[1] = skin.eye_centre[1];
  m.rest = skin.mesh;
  // Another person, another skin: the texture seed mixes in the id (the base keeps its own).
  const uint64_t tex_seed = options.id == 0
                                ? options.seed
                                : options.seed ^ (uint64_t(options.id) * 0x9E3779B97F4A7C15ull);
  m.rest.textures = {head::skin_texture(skin, m.opt.texture_size, tex_seed, m.params)};
  m.skin_end = m.rest.vertex_count();
  m.skin_normal = m.rest.normals;

  // Skin weights and the sparse regions.
  std::vector<int> valence(m.skin_end, 0);
  for (const auto& t : m.rest.triangles)
    for (int k = 0; k < 3; ++k) ++valence[t[k]];
  m.skin_w.resize(m.skin_end);
  m.skin_moves.resize(m.skin_end);
  for (size_t v = 0; v < m.skin_end; ++v) {
    const Eigen::Vector3f& p = m.rest.positions[v];
    const float c = skin.cos_theta[v], ay = std::fabs(p.y()), z = p.z();
    head::FaceWeights w = head::skin_face_weights(p);
    m.skin_w[v] = w;
    m.skin_moves[v] =
        w.jaw > 0 || w.prot > 0 || w.spread > 0 || w.corner > 0 || w.upper > 0 || w.lower > 0;
    if (c > 0.3f) {
      const float d = head::wrinkle_distance(p.y(), z);
      // Lateral side of the fold (the cheek) bulges when spreading; the fold itself deepens.
      const float groove = head::bump(sq(d / 3.5f));
      const float lateral = ay > 20.f + 0.45f * (25.f - z) ? 1.f : 0.f;
      const float bulge = lateral * head::bump(sq((d - 3.5f) / 4.f));
      const float dark = head::bump(sq(d / 3.f));
      if (groove > 0 || bulge > 0) m.wrinkle.push_back({int(v), groove, bulge, dark});
      const float pw = head::bump(sq((ay - 44.f) / 22.f) + sq((z - 6.f) / 20.f));
      if (pw > 0) m.puff.push_back({int(v), pw});
      const float lw = head::bump(sq(p.y() / 30.f) + sq((z + 63.f) / 22.f));
      if (lw > 0) m.larynx.push_back({int(v), lw});
    }
    if (c > 0.5f) {
      for (int e = 0; e < 2; ++e) {
        const float ady = std::fabs(p.y() - m.eye_centre[e].y()), dz = z - head::kEyeZ;
        const float f = std::max(0.f, 1.f - sq(ady / head::kEyeHalfWidth));
        const float zub = head::kEyeUpper * f;
        if (f <= 0.f || dz < 0.f) continue;
        const float fall = 1.f - head::smoothstep(zub + 0.3f, zub + 9.f, dz);
        const float shift = (head::kEyeUpper + head::kEyeLower) * f * 1.02f * fall;
        if (shift > 0.f) m.lids.push_back({int(v), e, shift});
      }
    }
  }
  // What moves at all (rigid bead sites must not) and how much (moving ones must).
  std::vector<float> mobility(m.skin_end, 0.f);
  std::vector<uint8_t> still(m.skin_end, 1);
  for (size_t v = 0; v < m.skin_end; ++v) {
    const head::FaceWeights& w = m.skin_w[v];
    mobility[v] = std::max({w.jaw, w.prot, w.spread, w.corner, w.upper, w.lower});
    still[v] = !m.skin_moves[v];
  }
  for (const auto& w : m.wrinkle) still[w.v] = 0;
  for (const auto* list : {&m.puff, &m.larynx})
    for (const auto& w : *list) still[w.v] = 0, mobility[w.v] = std::max(mobility[w.v], w.w);
  for (const auto& l : m.lids) still[l.v] = 0;

  // The other parts.
  m.lips = head::build_lips(options.lip_makeup, m.params);
  m.lips_begin = m.rest.vertex_count();
  m.rest.append(m.lips.mesh);
  m.lips_end = m.rest.vertex_count();
  m.cavity_begin = m.lips_end;
  m.rest.append(head::make_mouth_cavity());
  m.cavity_end = m.rest.vertex_count();
  for (size_t v = m.cavity_begin; v < m.cavity_end; ++v)
    m.cavity_jaw.push_back(1.f - head::smoothstep(-6.f, 2.f, m.rest.positions[v].z()));
  m.rest.append(head::make_teeth(true));
  m.jaw_parts_begin = m.rest.vertex_count();
  m.rest.append(head::make_teeth(false));
  m.rest.append(head::make_tongue());
  m.jaw_parts_end = m.rest.vertex_count();
  m.rest.append(head::make_eye(m.eye_centre[0], m.params.iris_rgb));
  m.rest.append(head::make_eye(m.eye_centre[1], m.params.iris_rgb));
  m.beads_begin = m.rest.vertex_count();
  m.tri_beads_begin = m.rest.triangle_count();

  // This speaker's warp, linearised at each rest vertex (none for the base speaker).
  m.jaw0.condyle_x = head::kCondyleX + m.params.condyle_dx_mm;
  m.jaw0.condyle_z = head::kCondyleZ + m.params.condyle_dz_mm;
  m.lt_rest = head::lower_incisor_edge();
  m.lt_warp = speaker_warp(m.params, m.lt_rest);
  m.lt_jac = speaker_warp_jacobian(m.params, m.lt_rest);
  if (!m.params.is_base()) {
    m.warp_rest.resize(m.beads_begin);
    m.warp_jac.resize(m.beads_begin);
    for (size_t v = 0; v < m.beads_begin; ++v) {
      m.warp_rest[v] = speaker_warp(m.params, m.rest.positions[v]);
      m.warp_jac[v] = speaker_warp_jacobian(m.params, m.rest.positions[v]);
    }
  }

  // Beads: the chosen skin vertices (used by triangles, one bead per vertex).
  if (m.params.is_base() && m.beads == kBeads) {
    std::vector<uint8_t> taken(m.skin_end, 0);
    m.bead_vertex.resize(kBeads);
    for (int b = 0; b < kBeads; ++b) {
      const auto& s = kBeadSites[b];
      float best = 1e18f;
      int bi = -1;
      for (size_t v = 0; v < m.skin_end; ++v) {
        if (valence[v] < 6 || taken[v]) continue;
        const Eigen::Vector3f& p = m.rest.positions[v];
        float d;
        if (std::isnan(s[0])) {
          if (skin.cos_theta[v] < 0.3f || m.skin_normal[v].x() < 0.f) continue;
          d = sq(p.y() - s[1]) + sq(p.z() - s[2]);
        } else {
          d = (p - Eigen::Vector3f(s[0], s[1], s[2])).squaredNorm();
        }
        if (d < best) best = d, bi = int(v);
      }
      m.bead_vertex[b] = bi;
      taken[bi] = 1;
    }
    m.rigid = rigid_points();
  } else {
    const uint64_t layout_seed = uint64_t(options.id) * 1000003ull + uint64_t(m.beads);
    m.bead_vertex =
        head::layout_beads(bead_skin(m, skin, valence, mobility, still), m.beads, layout_seed);
    m.rigid.assign(m.beads + kLipPoints + 2, false);
    for (int b = 0; b < head::rigid_bead_count(m.beads); ++b) m.rigid[b] = true;
  }
  m.names = m.beads == kBeads ? point_names() : point_names(m.beads);
  m.bead =
      head::make_sphere(0.5f * options.bead_diameter_mm, Eigen::Vector3f(0.05f, 0.6f, 0.1f), 7, 10);
  if (options.beads)
    for (int b = 0; b < m.beads; ++b) m.rest.append(m.bead);
  // Pose once at rest so the template's normals and bead positions are consistent.
  Mesh tmp = m.rest;
  PointArray pts;
  pose(Articulators{}, &tmp, &pts);
  m.rest.normals = tmp.normals;
}

Speaker::~Speaker() { delete impl_; }

void Speaker::pose(const Articulators& a, Mesh* mesh, PointArray* points_in_head) const {
  const Impl& m = *impl_;
  if (mesh->positions.size() != m.rest.positions.size() ||
      mesh->triangles.size() != m.rest.triangles.size() ||
      mesh->textures.size() != m.rest.textures.size() ||
      mesh->textures[0].data != m.rest.textures[0].data)  // another speaker's mesh
    *mesh = m.rest;
  auto& P = mesh->positions;
  auto& C = mesh->colors;
  std::copy(m.rest.positions.begin(), m.rest.positions.end(), P.begin());
  std::copy(m.rest.colors.begin(), m.rest.colors.end(), C.begin());

  head::JawPose jaw = m.jaw0;  // the speaker's condyle
  jaw.angle_rad = std::clamp(a.jaw_rotation_deg, -5.f, 30.f) * kDeg;
  jaw.forward_mm = a.jaw_forward_mm;
  const float sp = std::clamp(a.lip_spread, -1.f, 1.f), spp = std::max(sp, 0.f),
              spn = std::min(sp, 0.f), ws = m.opt.wrinkle_strength;

  // Skin: fold, cheek puff, larynx and eyelids on the rest shape, then mouth field and jaw.
  const float depth = 0.3f * (1.f + spn) + 1.6f * spp, dark = 0.10f * (1.f + spn) + 0.45f * spp;
  for (const auto& w : m.wrinkle) {
    P[w.v] += ws * (0.8f * spp * w.bulge - depth * w.groove) * m.skin_normal[w.v];
    C[w.v] *= std::max(0.f, 1.f - ws * dark * w.dark);
  }
  const float puff = std::clamp(a.cheek_puff, 0.f, 1.f);
  if (puff > 0)
    for (const auto& w : m.puff) P[w.v] += 6.f * puff * w.w * m.skin_normal[w.v];
  if (a.larynx_mm != 0)
    for (const auto& w : m.larynx) P[w.v].z() += a.larynx_mm * w.w;
  const float blink = std::clamp(a.blink, 0.f, 1.f);
  if (blink > 0)
    for (const auto& l : m.lids) {
      Eigen::Vector3f& p = P[l.v];
      p.z() -= blink * l.shift;
      const Eigen::Vector3f& ec = m.eye_centre[l.eye];
      const float dy = p.y() - ec.y(), dz = p.z() - ec.z();
      const float r2 = sq_(head::kEyeRadius + 1.f) - dy * dy - dz * dz;
      if (r2 > 0) p.x() = std::max(p.x(), ec.x() + std::sqrt(r2));
    }
  for (size_t v = 0; v < m.skin_end; ++v)
    if (m.skin_moves[v])
      P[v] = head::apply_jaw(head::apply_mouth(P[v], m.skin_w[v], a), m.skin_w[v].jaw, jaw);

  head::pose_lips(m.lips, a, jaw, P.data() + m.lips_begin);
  for (size_t v = m.cavity_begin; v < m.cavity_end; ++v)
    P[v] = head::apply_jaw(P[v], m.cavity_jaw[v - m.cavity_begin], jaw);
  for (size_t v = m.jaw_parts_begin; v < m.jaw_parts_end; ++v)
    P[v] = head::apply_jaw(P[v], 1.f, jaw);
  // Another speaker: the base head's posed shape through this speaker's (linearised) warp; a
  // vertex that did not move lands exactly on its warped rest position.
  if (!m.warp_rest.empty())
    for (size_t v = 0; v < m.beads_begin; ++v)
      P[v] = m.warp_rest[v] + m.warp_jac[v] * (P[v] - m.rest.positions[v]);

  accumulate_normals(mesh, m.tri_beads_begin, m.beads_begin);

  PointArray& pts = *points_in_head;
  pts.resize(size_t(m.beads + kLipPoints + 2));
  const float r = 0.5f * m.opt.bead_diameter_mm;
  const size_t nb = m.bead.vertex_count();
  for (int b = 0; b < m.beads; ++b) {
    const int v = m.bead_vertex[b];
    const Eigen::Vector3f centre = P[v] + r * mesh->normals[v];
    pts[b] = centre;
    if (!m.opt.beads) continue;
    const size_t base = m.beads_begin + b * nb;
    for (size_t i = 0; i < nb; ++i) {
      P[base + i] = centre + m.bead.positions[i];
      mesh->normals[base + i] = m.bead.normals[i];
    }
  }
  for (int i = 0; i < kLipPoints; ++i) pts[m.beads + i] = P[m.lips_begin + m.lips.truth[i]];
  pts[m.beads + kLipPoints] = Eigen::Vector3f::Zero();
  Eigen::Vector3f lt = head::apply_jaw(m.lt_rest, 1.f, jaw);
  if (!m.warp_rest.empty()) lt = m.lt_warp + m.lt_jac * (lt - m.lt_rest);
  pts[m.beads + kLipPoints + 1] = lt;
}

int Speaker::bead_count() const { return impl_->beads; }
int Speaker::point_count() const { return impl_->beads + kLipPoints + 2; }
const std::vector<std::string>& Speaker::names() const { return impl_->names; }
const std::vector<bool>& Speaker::rigid() const { return impl_->rigid; }
const SpeakerOptions& Speaker::options() const { return impl_->opt; }
const SpeakerParams& Speaker::params() const { return impl_->params; }
bool Speaker::described() const { return !impl_->params.is_base() || impl_->beads != kBeads; }

}  // namespace mother::sim
