// Drawing speaker N, its habits and its shape warp (contract in sim/speaker_params.hpp; the
// ranges are listed, one line each, in sim/speaker.hpp).
#include "sim/speaker_params.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sim/head_shape.hpp"
#include "sim/random.hpp"

namespace mother::sim {
namespace {

// splitmix64: a small, well-mixed generator; the draw order below is part of the contract
// (changing it changes every speaker).
struct Rng : SplitMix {
  float uniform(float a, float b) { return a + (b - a) * float(double(next() >> 11) * 0x1p-53); }
  // Index drawn with the given weights.
  template <size_t N>
  int pick(const float (&w)[N]) {
    float total = 0;
    for (float x : w) total += x;
    float u = uniform(0.f, total);
    for (size_t i = 0; i < N; ++i)
      if ((u -= w[i]) < 0.f) return int(i);
    return int(N) - 1;
  }
};

float srgb(float l) {
  l = std::clamp(l, 0.f, 1.f);
  return l <= 0.0031308f ? 12.92f * l : 1.055f * std::pow(l, 1 / 2.4f) - 0.055f;
}

// Palettes (linear RGB).
const Eigen::Vector3f kHair[] = {
    {0.025f, 0.022f, 0.020f},  // black
    {0.110f, 0.075f, 0.050f},  // dark brown (the base speaker's)
    {0.200f, 0.120f, 0.070f},  // brown
    {0.300f, 0.110f, 0.050f},  // auburn
    {0.500f, 0.370f, 0.200f},  // blond
    {0.380f, 0.380f, 0.370f},  // grey
};
const float kHairWeight[] = {2, 3, 3, 1, 1.5f, 1};
const Eigen::Vector3f kIris[] = {
    {0.12f, 0.07f, 0.04f},  // dark brown
    {0.22f, 0.14f, 0.07f},  // brown (the base speaker's)
    {0.28f, 0.23f, 0.10f},  // hazel
    {0.14f, 0.28f, 0.14f},  // green
    {0.16f, 0.28f, 0.48f},  // blue
    {0.33f, 0.36f, 0.38f},  // grey
};
const float kIrisWeight[] = {3, 3, 1.5f, 1, 1.5f, 1};

}  // namespace

float srgb_blueness(const Eigen::Vector3f& c) {
  const float r = srgb(c.x()), g = srgb(c.y()), b = srgb(c.z());
  return (b - std::max(r, g)) / std::max(1e-6f, r + g + b);
}

SpeakerParams SpeakerParams::draw(int64_t id) {
  SpeakerParams p;
  if (id <= 0) return p;
  p.id = id;
  Rng r{uint64_t(id) * 0xD1B54A32D192ED03ull + 0x5EED5EED};
  // Shape.
  p.head_length = r.uniform(0.90f, 1.10f);
  p.head_width = r.uniform(0.90f, 1.10f);
  p.head_height = r.uniform(0.90f, 1.10f);
  p.lower_face_height = r.uniform(0.94f, 1.06f);
  p.jaw_width = r.uniform(0.94f, 1.06f);
  p.chin_forward_mm = r.uniform(-4.f, 4.f);
  p.nose_size = r.uniform(0.80f, 1.25f);
  p.nose_width = r.uniform(0.85f, 1.20f);
  p.chin_fullness = r.uniform(0.6f, 1.6f);
  p.cheekbones = r.uniform(0.7f, 1.3f);
  p.brow_ridge = r.uniform(0.6f, 1.4f);
  p.cheek_fullness_mm = r.uniform(0.f, 4.f);
  // Lips.
  p.lip_width = r.uniform(0.88f, 1.14f);
  p.upper_lip_thickness = r.uniform(0.80f, 1.25f);
  p.lower_lip_thickness = r.uniform(0.80f, 1.25f);
  p.lip_eversion_mm = r.uniform(-1.f, 2.f);
  p.cupid_bow = r.uniform(0.3f, 1.8f);
  // Jaw.
  p.condyle_dx_mm = r.uniform(-5.f, 5.f);
  p.condyle_dz_mm = r.uniform(-4.f, 4.f);
  // Articulation (names() order). Closure, asymmetry's gain and blink are not habits.
  const float glo[kArticulatorCount] = {0.75f, 0.5f, 0.7f, 0.7f, 1, 0.8f, 0.6f, 0.6f, 1, 0.6f, 1};
  const float ghi[kArticulatorCount] = {1.25f, 1.5f, 1.3f, 1.3f, 1, 1.2f, 1.4f, 1.4f, 1, 1.4f, 1};
  const float olo[kArticulatorCount] = {-1.f, -0.5f, -0.5f, -0.12f, 0, 0, 0, -1.f, -0.2f, 0, 0};
  const float ohi[kArticulatorCount] = {1.5f, 0.5f, 1.5f, 0.12f, 0, 0, 0.6f, 1.f, 0.2f, 0, 0};
  for (int k = 0; k < kArticulatorCount; ++k) {
    p.gain[k] = r.uniform(glo[k], ghi[k]);
    p.offset[k] = r.uniform(olo[k], ohi[k]);
  }
  // Look.
  const float light = r.uniform(0.28f, 1.15f), warm = r.uniform(-0.08f, 0.08f);
  p.skin_rgb = Eigen::Vector3d(0.60 * light * (1 + warm), 0.40 * light, 0.31 * light * (1 - warm));
  p.blotches = r.uniform(0.6f, 1.6f);
  p.grain = r.uniform(0.6f, 1.6f);
  p.redness = r.uniform(0.5f, 1.8f);
  p.rosiness = r.uniform(0.f, 2.5f);
  p.hair_rgb = kHair[r.pick(kHairWeight)] * r.uniform(0.8f, 1.2f);
  const Eigen::Vector3f skin = p.skin_rgb.cast<float>();
  // Brows: between the skin and the hair colour (they multiply the skin albedo).
  p.brow_rgb = (0.3f * skin + 0.7f * p.hair_rgb).cwiseQuotient(skin).cwiseMin(1.f);
  p.hairline_mm = r.uniform(-4.f, 14.f);
  p.iris_rgb = kIris[r.pick(kIrisWeight)];
  // Lip make-up: still the paper's blue, in other shades; well above the measurement's 0.12.
  for (int tries = 0; tries < 64; ++tries) {
    const Eigen::Vector3f c(r.uniform(0.02f, 0.16f), r.uniform(0.03f, 0.20f),
                            r.uniform(0.35f, 0.75f));
    if (srgb_blueness(c) >= 0.25f) {
      p.lip_rgb = c;
      break;
    }
  }
  // The lips' own colour, relative to the skin: a little darker in red, much darker in green and
  // blue (blood under a thinner epidermis): in CIELAB about 8..15 lower L* and 5..15 higher a*
  // than the skin, as measured on real faces. Drawn after everything else so that the values
  // above stay those of before natural speakers. Red/green ≥ 0.60 / 0.45 = 1.33 × the skin's:
  // the lips are always redder than the skin, by a margin that varies as on real faces.
  const float lr = r.uniform(0.60f, 0.85f), lg = r.uniform(0.30f, 0.45f),
              lb = r.uniform(0.36f, 0.54f);
  p.natural_lip_rgb = skin.cwiseProduct(Eigen::Vector3f(lr, lg, lb));
  return p;
}

std::vector<std::pair<std::string, double>> SpeakerParams::fields() const {
  std::vector<std::pair<std::string, double>> f = {
      {"shape.head_length", head_length},
      {"shape.head_width", head_width},
      {"shape.head_height", head_height},
      {"shape.lower_face_height", lower_face_height},
      {"shape.jaw_width", jaw_width},
      {"shape.chin_forward_mm", chin_forward_mm},
      {"shape.nose_size", nose_size},
      {"shape.nose_width", nose_width},
      {"shape.chin_fullness", chin_fullness},
      {"shape.cheekbones", cheekbones},
      {"shape.brow_ridge", brow_ridge},
      {"shape.cheek_fullness_mm", cheek_fullness_mm},
      {"lips.width", lip_width},
      {"lips.upper_thickness", upper_lip_thickness},
      {"lips.lower_thickness", lower_lip_thickness},
      {"lips.eversion_mm", lip_eversion_mm},
      {"lips.cupid_bow", cupid_bow},
      {"lips.makeup_rgb.r", lip_rgb.x()},
      {"lips.makeup_rgb.g", lip_rgb.y()},
      {"lips.makeup_rgb.b", lip_rgb.z()},
      {"lips.makeup_blueness", srgb_blueness(lip_rgb)},
      {"jaw.condyle_dx_mm", condyle_dx_mm},
      {"jaw.condyle_dz_mm", condyle_dz_mm},
      {"look.skin_rgb.r", skin_rgb.x()},
      {"look.skin_rgb.g", skin_rgb.y()},
      {"look.skin_rgb.b", skin_rgb.z()},
      {"look.blotches", blotches},
      {"look.grain", grain},
      {"look.redness", redness},
      {"look.rosiness", rosiness},
      {"look.hair_rgb.r", hair_rgb.x()},
      {"look.hair_rgb.g", hair_rgb.y()},
      {"look.hair_rgb.b", hair_rgb.z()},
      {"look.hairline_mm", hairline_mm},
      {"look.iris_rgb.r", iris_rgb.x()},
      {"look.iris_rgb.g", iris_rgb.y()},
      {"look.iris_rgb.b", iris_rgb.z()},
  };
  const auto& names = Articulators::names();
  for (int k = 0; k < kArticulatorCount; ++k) {
    f.push_back({"articulation.gain." + names[k], gain[k]});
    f.push_back({"articulation.offset." + names[k], offset[k]});
  }
  return f;
}

Articulators apply_habits(const SpeakerParams& p, const Articulators& a) {
  if (p.is_base()) return a;
  // Clamp ranges: the articulators' documented ranges, with a little room for the gains.
  static const float lo[kArticulatorCount] = {-3, -3, 0, -1, 0, 0, 0, -7, -1, 0, 0};
  static const float hi[kArticulatorCount] = {30, 5, 13, 1, 1, 9.5f, 7, 7, 1, 1, 1};
  const std::vector<float> v = a.values();
  float out[kArticulatorCount];
  for (int k = 0; k < kArticulatorCount; ++k)
    out[k] = std::clamp(p.gain[k] * v[k] + p.offset[k], lo[k], hi[k]);
  Articulators b;
  b.jaw_rotation_deg = out[0];
  b.jaw_forward_mm = out[1];
  b.lip_protrusion_mm = out[2];
  b.lip_spread = out[3];
  b.lip_closure = out[4];
  b.lower_lip_raise_mm = out[5];
  b.upper_lip_raise_mm = out[6];
  b.larynx_mm = out[7];
  b.asymmetry = out[8];
  b.cheek_puff = out[9];
  b.blink = out[10];
  return b;
}

Eigen::Vector3f speaker_warp(const SpeakerParams& p, const Eigen::Vector3f& q) {
  if (p.is_base()) return q;
  using head::bump;
  using head::smoothstep;
  auto sq = [](float t) { return t * t; };
  const float x = q.x(), y = q.y(), z = q.z();
  // Local fields round the mouth (they vanish at the incisors: smoothstep in x).
  const float mouth = bump(sq(y / 48.f) + sq(z / 30.f)) * smoothstep(-10.f, 4.f, x);
  const float lips = bump(sq(y / 36.f) + sq(z / 24.f)) * smoothstep(0.f, 6.f, x);
  const float thick = p.lower_lip_thickness +
                      (p.upper_lip_thickness - p.lower_lip_thickness) * smoothstep(-3.f, 3.f, z);
  const float front_lips = bump(sq(y / 30.f) + sq(z / 16.f)) * smoothstep(4.f, 9.f, x);
  float x1 = x + p.lip_eversion_mm * front_lips;
  float y1 = y * (1.f + (p.lip_width - 1.f) * mouth);
  float z1 = z * (1.f + (thick - 1.f) * lips);
  // Lower face forward: below the occlusal plane, in front of the ramus.
  x1 += p.chin_forward_mm * (1.f - smoothstep(-35.f, 0.f, z)) * smoothstep(-70.f, -20.f, x);
  // Global proportions: lower face height and jaw width blend in below the occlusal plane.
  const float below = 1.f - smoothstep(-25.f, 5.f, z), lower = 1.f - smoothstep(-40.f, 20.f, z);
  const float sz = p.head_height * (1.f + (p.lower_face_height - 1.f) * below);
  const float sy = p.head_width * (1.f + (p.jaw_width - 1.f) * lower);
  return Eigen::Vector3f(x1 * p.head_length, y1 * sy, z1 * sz);
}

Eigen::Matrix3f speaker_warp_jacobian(const SpeakerParams& p, const Eigen::Vector3f& x) {
  if (p.is_base()) return Eigen::Matrix3f::Identity();
  const float h = 0.05f;
  Eigen::Matrix3f J;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3f d = Eigen::Vector3f::Zero();
    d[k] = h;
    J.col(k) = (speaker_warp(p, x + d) - speaker_warp(p, x - d)) / (2 * h);
  }
  return J;
}

}  // namespace mother::sim
