// sim/head_shape.hpp — internal to the virtual speaker: the rest shape of the skin and the
// anatomical constants every part of the head agrees on (head frame, mm; see sim/speaker.hpp).
//
//   head::Skin skin = head::build_skin(options, params);  // grid mesh, rest positions, uv, colours
//   cv::Mat albedo = head::skin_texture(skin, 1024, 7, params);  // CV_32FC3, BGR linear
//
// The skin is one (column, row) grid: columns go round the head (angle θ, seam at the back,
// duplicated so uv stays continuous), rows go from the crown down to the neck by arc length,
// denser on the face. Face features are smooth compact bumps along the base surface normal, so
// a region outside a bump's support is *exactly* untouched (the rigid beads rely on this).
// The mouth (between the lips) and the eye openings are holes in the grid: the lip tubes, the
// inner mouth and the eyeballs fill them. This is the *base* head: another speaker changes the
// features' gains here (SpeakerParams) and the proportions by a warp (sim/speaker_params.hpp),
// so the constants below stay in base-head coordinates.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "sim/mesh.hpp"
#include "sim/speaker.hpp"
#include "sim/speaker_params.hpp"

namespace mother::sim::head {

// --- Anatomy shared by skin, lips, teeth and jaw (head frame, mm). ---
inline constexpr float kMouthHalfWidth = 25.f;  // lip corner |y| at rest (mouth 50 mm wide)
inline constexpr float kLipArchRadius = 45.f;   // the lips follow x = x0 - y^2 / (2 R)
inline constexpr float kLipContactX = 8.8f;     // midline lip contact (stomion), x
inline constexpr float kCondyleX = -85.f;       // condyle axis (parallel to y) position
inline constexpr float kCondyleZ = 10.f;
inline constexpr float kEyeY = 33.f;  // eyeball centres at (eye_x, ±kEyeY, kEyeZ)
inline constexpr float kEyeZ = 58.f;
inline constexpr float kEyeRadius = 12.f;
inline constexpr float kEyeHalfWidth = 11.f;  // eye opening (almond) half-width
inline constexpr float kEyeUpper = 4.6f;      // almond half-heights above / below the centre
inline constexpr float kEyeLower = 4.0f;

// Compact smooth bump of a squared normalised radius: 1 at 0, 0 (with zero slope) from 1 on.
inline float bump(float r2) { return r2 < 1.f ? (1.f - r2) * (1.f - r2) : 0.f; }
inline float smoothstep(float a, float b, float x) {
  float t = (x - a) / (b - a);
  t = t < 0.f ? 0.f : (t > 1.f ? 1.f : t);
  return t * t * (3.f - 2.f * t);
}

// Rest-frame distance from (y, z) to the naso-genian fold curve on the side of sign(y)
// (from the nose wing down past the mouth corner), in mm.
float wrinkle_distance(float y, float z);

// Jaw weight of a skin point at rest: 1 moves rigidly with the mandible, 0 rigid with the
// skull; smooth, and exactly 0 on the upper face.
float skin_jaw_weight(const Eigen::Vector3f& p);

struct Skin {
  int cols = 0;  // vertices per row (the last column duplicates the first: uv seam)
  int rows = 0;
  Mesh mesh;                     // rest positions, normals, uv, base colours, triangles (texture 0)
  std::vector<float> cos_theta;  // per vertex: cos of the column angle (> 0 faces forward)
  Eigen::Vector3f eye_centre[2];  // right (-y), left (+y) eyeball centres
};

// Base-head hairline height (z, mm) by the cosine of the column angle: forehead, temples, above
// the ears, nape. A speaker's own hairline is this + SpeakerParams::hairline_mm.
float hairline(float cos_theta);

// The rest skin of speaker `p` (feature gains; the warp comes later, when posing).
Skin build_skin(const SpeakerOptions& options, const SpeakerParams& p = {});

// Skin albedo for `skin`'s uv: a skin tone with low-frequency blotches and fine grain, and the
// hair (whose boundary needs more resolution than the grid has), seeded; tone, amplitudes, hair
// colour and hairline from `p`.
cv::Mat skin_texture(const Skin& skin, int size, uint64_t seed, const SpeakerParams& p = {});

}  // namespace mother::sim::head
