// sim/speaker_params.hpp — who the virtual speaker is: the parameters that make speaker N a
// different person, drawn deterministically from N (ranges documented in sim/speaker.hpp).
//
//   sim::SpeakerParams p = sim::SpeakerParams::draw(7);  // id 0 gives SpeakerParams{} (base)
//   Eigen::Vector3f x = sim::speaker_warp(p, rest);      // base head → this speaker's head
//   sim::Articulators a = sim::apply_habits(p, sim::phoneme_target("a"));
//
// Three kinds of parameters:
//   - shape: smooth fields over the base head (sim/head_shape), applied by speaker_warp() to the
//     posed base head (sim/speaker.cpp linearises it at each vertex's rest position, so the
//     features travel with the tissue), and feature gains used while the skin is built;
//   - articulation: per-articulator gains and offsets (apply_habits) on what the script asks for:
//     how far this speaker's jaw opens for [a], how much the lips round for [u], ...;
//   - look: skin tone and texture, hair, eye colour, the lip make-up shade and the lips' own
//     colour (drawn last: the draws before it are those of before natural speakers).
// Every default member value is the base speaker's (id 0): with them the head code computes
// exactly what it did before there were several speakers (byte-identical renders).
//
// Pitfalls: speaker_warp() keeps the head frame (the origin, the upper incisors' edge, is a fixed
// point); it is not rigid, so only the base speaker's jaw is an exact rotation about the
// condyle. The habits change the truth's articulators too (they are what the speaker did).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sim/speaker.hpp"

namespace mother::sim {

inline constexpr int kArticulatorCount = 11;  // Articulators::names().size()

struct SpeakerParams {
  int64_t id = 0;  // 0: the base speaker, every field below at its default
  // --- Shape: global proportions (scales about the incisors' edge, the head-frame origin).
  float head_length = 1, head_width = 1, head_height = 1;
  float lower_face_height = 1;  // extra z scale of the face below the occlusal plane
  float jaw_width = 1;          // extra y scale of the lower face
  float chin_forward_mm = 0;    // lower face forward (+) / back (-)
  // --- Shape: feature gains on the base head's bumps (sim/head_shape.cpp).
  float nose_size = 1, nose_width = 1, chin_fullness = 1, cheekbones = 1, brow_ridge = 1;
  float cheek_fullness_mm = 0;  // extra soft-cheek fullness along the normal
  // --- Lips.
  float lip_width = 1;            // mouth width (lips and the skin round them)
  float upper_lip_thickness = 1;  // vermilion height scales
  float lower_lip_thickness = 1;
  float lip_eversion_mm = 0;  // the lips' front pushed forward (+)
  float cupid_bow = 1;        // height of the upper border's bow
  // --- Jaw: the condyle axis moves by these from (kCondyleX, kCondyleZ), base-head mm.
  float condyle_dx_mm = 0, condyle_dz_mm = 0;
  // --- Articulation: a' = gain * a + offset per articulator (Articulators::names() order).
  std::array<float, kArticulatorCount> gain{1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  std::array<float, kArticulatorCount> offset{};
  // --- Look (linear RGB).
  Eigen::Vector3d skin_rgb{0.60, 0.40, 0.31};  // skin tone (double: the texture's own type)
  float blotches = 1, grain = 1, redness = 1, rosiness = 1;  // texture amplitudes
  Eigen::Vector3f hair_rgb{0.11f, 0.075f, 0.05f};
  Eigen::Vector3f brow_rgb{0.30f, 0.22f, 0.18f};  // multiplies the skin albedo
  float hairline_mm = 0;                          // + recedes (higher forehead)
  Eigen::Vector3f iris_rgb{0.22f, 0.14f, 0.07f};
  Eigen::Vector3f lip_rgb{0.05f, 0.12f, 0.55f};  // make-up shade
  // The lips' own colour (natural speakers, no make-up): the skin tone × per-channel factors
  // (sim/speaker.hpp gives their ranges). The base speaker's: its skin × (0.72, 0.37, 0.45).
  Eigen::Vector3f natural_lip_rgb{0.432f, 0.148f, 0.14f};

  bool is_base() const { return id == 0; }
  // Draws speaker `id` (> 0) from the documented ranges; id 0 returns the base.
  static SpeakerParams draw(int64_t id);
  // Named values for the truth's `speaker` object: "group.name" keys, fixed order.
  std::vector<std::pair<std::string, double>> fields() const;
};

// What this speaker does when asked for `a`: per-articulator gain and offset, clamped to the
// articulators' ranges (sim/speaker.hpp). The base speaker returns `a` unchanged.
Articulators apply_habits(const SpeakerParams& p, const Articulators& a);

// Base head (head frame, mm) → this speaker's head. Smooth; W(0) = 0.
Eigen::Vector3f speaker_warp(const SpeakerParams& p, const Eigen::Vector3f& x);
// Its Jacobian at x (central differences), column-major 3x3.
Eigen::Matrix3f speaker_warp_jacobian(const SpeakerParams& p, const Eigen::Vector3f& x);

// Blueness (b − max(r, g)) / (r + g + b) of a linear RGB colour once sRGB-encoded: what the
// project's lip measurement sees on a lit, unshaded pixel.
float srgb_blueness(const Eigen::Vector3f& linear_rgb);

}  // namespace mother::sim
