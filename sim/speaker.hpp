// sim/speaker.hpp — the virtual speaker: a detailed head whose shape is driven by articulators
// in the speaker's own (nonlinear) terms, wearing 32 green beads and blue lip make-up.
//
//   sim::Speaker speaker(sim::SpeakerOptions{});
//   sim::Articulators a = sim::phoneme_target("a");
//   sim::Mesh mesh;                 // reused between frames: pose() only overwrites
//   sim::PointArray pts;
//   speaker.pose(a, &mesh, &pts);   // both in the head frame, mm
//
// The head frame is the occlusal frame, fixed to the skull and defined by the bite plate:
// origin at the midpoint of the upper incisors' cutting edge, +x forward (out of the face,
// anterior), +y to the speaker's left, +z up; the occlusal plane is z = 0.
//
// Truth points, in point_names() order (full layout in sim/speaker.cpp):
//   B01..B32  bead *centres* (the skin point a bead is glued to + one bead radius along the posed
//             skin normal), all on the speaker's left (+y: the side the default rig's mirror
//             sees; the paper's mirror and beads were on the speaker's right), a few near the
//             midline. B01..B10 are rigid with the skull (rigid_points()).
//   L01..L30  lip surface points: L01/L02 right/left corners, L03..L09 upper outer contour,
//             L10..L14 lower outer, L15..L19 upper inner (contact edge), L20..L24 lower inner,
//             L25..L30 most anterior lines. Lip aperture = |L17 - L22|.
//   UT, LT    upper (always the origin) and lower incisors' edge midpoints.
// The jaw turns about the condyle axis (parallel to y through x = -85, z = +10 mm; positive
// opens, chin down), then translates by jaw_forward_mm along x. lip_closure = 1 brings the lips
// together (compressed) for any jaw opening up to ~11 degrees.
//
// Pitfalls: this is *not* a linear blend-shape model: the pipeline must learn one from images.
// Nuisance motions (asymmetry, cheek puff, blink) are deliberately outside any 6-parameter
// model. pose() is called once per rendered frame: it must stay well under a millisecond or two.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sim/mesh.hpp"

namespace mother::sim {

inline constexpr int kPointCount = 64;     // 32 beads, 30 lip points, UT, LT
using PointArray = std::array<Eigen::Vector3f, kPointCount>;

// Ground-truth articulators. Zero is the rest (prephonatory) posture: jaw nearly closed, lips
// relaxed and touching lightly or just apart.
struct Articulators {
  float jaw_rotation_deg = 0;   // jaw opening about the condyle axis, 0 (rest) .. 25 (wide open)
  float jaw_forward_mm = 0;     // jaw translation along the occlusal plane, -2 .. +4
  float lip_protrusion_mm = 0;  // both lips forward, 0 .. 10
  float lip_spread = 0;         // -1 (rounded, narrow) .. +1 (spread, wide)
  float lip_closure = 0;        // 0 (no extra effort) .. 1 (lips pressed together, compressed)
  float lower_lip_raise_mm = 0; // lower lip up/back toward the upper incisors (labiodentals), 0..8
  float upper_lip_raise_mm = 0; // upper lip raised (exposes upper teeth), 0 .. 5
  float larynx_mm = 0;          // larynx / pharyngeal skin motion, -5 (down) .. +5 (up)
  float asymmetry = 0;          // nuisance: left/right asymmetry of the mouth corners, -1 .. 1
  float cheek_puff = 0;         // nuisance: 0 .. 1
  float blink = 0;              // nuisance: 0 open .. 1 closed

  // Names in a fixed order ("jaw_rotation_deg", ...), the keys of the truth's `articulators`.
  static const std::vector<std::string>& names();
  std::vector<float> values() const;  // same order as names()
  std::map<std::string, float> to_map() const;
  // Linear interpolation a + s (b - a), per field (for the trajectory code).
  static Articulators lerp(const Articulators& a, const Articulators& b, float s);
};

struct SpeakerOptions {
  uint64_t seed = 1;              // skin texture noise; same seed, same speaker
  float bead_diameter_mm = 3.0f;  // 2..5; the paper's green beads
  bool beads = true;              // glue the 32 beads on
  bool lip_makeup = true;         // blue lips (the paper's make-up); false: natural lip colour
  int texture_size = 1024;        // skin texture side in texels, 256..4096: detail vs memory
  float wrinkle_strength = 1.0f;  // naso-genian wrinkle depth/darkening scale, 0..2

  bool check(std::string* why) const;
};

class Speaker {
 public:
  explicit Speaker(const SpeakerOptions& options);
  ~Speaker();
  Speaker(const Speaker&) = delete;
  Speaker& operator=(const Speaker&) = delete;

  // Poses the head: the full mesh (skin with texture, lips, inner mouth cavity, teeth, tongue
  // tip, eyes, beads) and the 64 truth points, both in the head frame (mm). `mesh` topology and
  // textures are identical for every call, only positions/normals/colors change.
  void pose(const Articulators& a, Mesh* mesh, PointArray* points_in_head) const;

  // The 64 point names in the fixed order model/ uses: "B01".."B32", "L01".."L30", "UT", "LT".
  static const std::vector<std::string>& point_names();
  // True for beads glued where the skin is rigid with the skull (nose, forehead, upper cheek):
  // they give the head pose. Size 64; false for lips and incisors.
  static const std::vector<bool>& rigid_points();

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace mother::sim
