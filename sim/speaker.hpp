// sim/speaker.hpp — the virtual speaker: a detailed head whose shape is driven by articulators
// in the speaker's own (nonlinear) terms, wearing green beads (32 by default) and blue lip
// make-up. Speaker 0 is the base speaker; any other id draws another person.
//
//   sim::SpeakerOptions o;
//   o.id = 7;                       // 0: the base speaker (the fixtures' one)
//   sim::Speaker speaker(o);
//   sim::Articulators a = sim::phoneme_target("a");
//   sim::Mesh mesh;                 // reused between frames: pose() only overwrites
//   sim::PointArray pts;            // resized to speaker.point_count()
//   speaker.pose(a, &mesh, &pts);   // both in the head frame, mm
//
// The head frame is the occlusal frame, fixed to the skull and defined by the bite plate:
// origin at the midpoint of the upper incisors' cutting edge, +x forward (out of the face,
// anterior), +y to the speaker's left, +z up; the occlusal plane is z = 0.
//
// Truth points, in names() order (full layout in sim/speaker.cpp); K = beads_count (32):
//   B01..BK   bead *centres* (the skin point a bead is glued to + one bead radius along the posed
//             skin normal), all on the speaker's left (+y: the side the default rig's mirror
//             sees; the paper's mirror and beads were on the speaker's right), a few near the
//             midline. The first ones are rigid with the skull (rigid(): B01..B10 of 32).
//   L01..L30  lip surface points: L01/L02 right/left corners, L03..L09 upper outer contour,
//             L10..L14 lower outer, L15..L19 upper inner (contact edge), L20..L24 lower inner,
//             L25..L30 most anterior lines. Lip aperture = |L17 - L22|.
//   UT, LT    upper (always the origin) and lower incisors' edge midpoints.
// The jaw turns about the condyle axis (parallel to y through x = -85, z = +10 mm; positive
// opens, chin down), then translates by jaw_forward_mm along x. lip_closure = 1 brings the lips
// together (compressed) for any jaw opening up to ~11 degrees.
//
// Speakers (SpeakerOptions::id = N > 0; sim/speaker_params.hpp draws them from N, uniformly in
// these ranges; "×" scales the base head's value, "mm" shifts it):
//   head length / width / height    × 0.90 .. 1.10 each (about the incisors' edge)
//   lower face height (z < 0)       × 0.94 .. 1.06, on top of the head height (both: ±17 %)
//   jaw (lower face) width          × 0.94 .. 1.06, on top of the head width
//   lower face forward              -4 .. +4 mm (prognathism)
//   nose ridge height / nose width  × 0.80 .. 1.25 / × 0.85 .. 1.20
//   chin / cheekbones / brow ridge  × 0.60 .. 1.60 / × 0.70 .. 1.30 / × 0.60 .. 1.40
//   soft cheek fullness             +0 .. +4 mm along the normal
//   lip (mouth) width               × 0.88 .. 1.14 (lips and the skin round them)
//   upper / lower lip thickness     × 0.80 .. 1.25 each (vermilion height)
//   lip eversion                    -1 .. +2 mm (the lips' front pushed forward)
//   cupid's bow height              × 0.30 .. 1.80
//   condyle axis position           x -5 .. +5 mm, z -4 .. +4 mm
//   jaw opening (jaw_rotation_deg)  gain 0.75 .. 1.25, offset -1 .. +1.5 deg
//   jaw_forward_mm                  gain 0.50 .. 1.50, offset -0.5 .. +0.5 mm
//   lip_protrusion_mm               gain 0.70 .. 1.30, offset -0.5 .. +1.5 mm (result >= 0)
//   lip_spread                      gain 0.70 .. 1.30, offset -0.12 .. +0.12
//   lower_lip_raise_mm              gain 0.80 .. 1.20
//   upper_lip_raise_mm              gain 0.60 .. 1.40, offset 0 .. +0.6 mm
//   larynx_mm                       gain 0.60 .. 1.40, offset -1 .. +1 mm
//   cheek_puff                      gain 0.60 .. 1.40
//   asymmetry                       offset -0.2 .. +0.2 (a habitual one; closure, blink: as is)
//   skin tone                       × 0.28 .. 1.15 lightness of (0.60, 0.40, 0.31), warmth ±8 %
//   skin blotches / grain           × 0.6 .. 1.6 / × 0.6 .. 1.6
//   skin redness / cheek rosiness   × 0.5 .. 1.8 / × 0 .. 2.5
//   hair colour                     black, dark brown, brown, auburn, blond, grey (weights
//                                   2 3 3 1 1.5 1), × 0.8 .. 1.2
//   hairline                        -4 .. +14 mm (+: higher forehead)
//   eye colour                      dark brown, brown, hazel, green, blue, grey (3 3 1.5 1 1.5 1)
//   lip make-up shade (linear RGB)  r 0.02 .. 0.16, g 0.03 .. 0.20, b 0.35 .. 0.75, kept when
//                                   sRGB blueness (b - max(r,g)) / (r+g+b) >= 0.25 (base 0.28)
//   natural lip colour (linear RGB) skin tone × (r 0.60 .. 0.85, g 0.30 .. 0.45, b 0.36 .. 0.54):
//                                   no make-up (lip_makeup false); always darker and redder than
//                                   the skin (red/green ≥ 1.33 × the skin's); base × (0.72,
//                                   0.37, 0.45) = (0.432, 0.148, 0.14)
//   beads                           random sites (sim/speaker_beads.hpp); also for id 0 when
//                                   beads_count != 32
// Habits apply to the script's articulators (Scene::script_at), so the truth reports what the
// speaker did. Speaker 0 with 32 beads renders exactly as before speakers existed.
//
// A natural speaker (beads false and lip_makeup false; a scene's `speaker: {natural: true}`):
// a bare face. No bead is drawn, but the truth points are the same (B01..BK where the bead
// centres would be: a natural render's truth equals the beaded one's, point for point). The
// lips wear their own colour with a soft, low-contrast vermilion border (sim/lips.cpp).
//
// Pitfalls: this is *not* a linear blend-shape model: the pipeline must learn one from images.
// Nuisance motions (asymmetry, cheek puff, blink) are deliberately outside any 6-parameter
// model. pose() is called once per rendered frame: it must stay well under a millisecond or two.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sim/mesh.hpp"

namespace mother::sim {

inline constexpr int kDefaultBeads = 32;
inline constexpr int kMinBeads = 20, kMaxBeads = 40;
inline constexpr int kLipPoints = 30;
inline constexpr int kPointCount = kDefaultBeads + kLipPoints + 2;  // default: 64 (B, L, UT, LT)
// A speaker's truth points: beads_count + 32 of them (Speaker::point_count()).
using PointArray = std::vector<Eigen::Vector3f>;

// Ground-truth articulators. Zero is the rest (prephonatory) posture: jaw nearly closed, lips
// relaxed and touching lightly or just apart.
struct Articulators {
  float jaw_rotation_deg = 0;    // jaw opening about the condyle axis, 0 (rest) .. 25 (wide open)
  float jaw_forward_mm = 0;      // jaw translation along the occlusal plane, -2 .. +4
  float lip_protrusion_mm = 0;   // both lips forward, 0 .. 10
  float lip_spread = 0;          // -1 (rounded, narrow) .. +1 (spread, wide)
  float lip_closure = 0;         // 0 (no extra effort) .. 1 (lips pressed together, compressed)
  float lower_lip_raise_mm = 0;  // lower lip up/back toward the upper incisors (labiodentals), 0..8
  float upper_lip_raise_mm = 0;  // upper lip raised (exposes upper teeth), 0 .. 5
  float larynx_mm = 0;           // larynx / pharyngeal skin motion, -5 (down) .. +5 (up)
  float asymmetry = 0;           // nuisance: left/right asymmetry of the mouth corners, -1 .. 1
  float cheek_puff = 0;          // nuisance: 0 .. 1
  float blink = 0;               // nuisance: 0 open .. 1 closed

  // Names in a fixed order ("jaw_rotation_deg", ...), the keys of the truth's `articulators`.
  static const std::vector<std::string>& names();
  std::vector<float> values() const;  // same order as names()
  std::map<std::string, float> to_map() const;
  // Linear interpolation a + s (b - a), per field (for the trajectory code).
  static Articulators lerp(const Articulators& a, const Articulators& b, float s);
};

struct SpeakerOptions {
  int64_t id = 0;                   // who: 0 the base speaker, N > 0 another person drawn from N
  int beads_count = kDefaultBeads;  // kMinBeads..kMaxBeads; != 32 (or id != 0): random sites
  uint64_t seed = 1;                // skin texture noise (mixed with id); same seed, same skin
  float bead_diameter_mm = 3.0f;    // 2..5; the paper's green beads
  bool beads = true;                // glue the beads on (false: truth points only)
  bool lip_makeup = true;           // blue lips (the paper's make-up); false: natural lip colour
                                    // (SpeakerParams::natural_lip_rgb, a soft border)
  int texture_size = 1024;          // skin texture side in texels, 256..4096: detail vs memory
  float wrinkle_strength = 1.0f;    // naso-genian wrinkle depth/darkening scale, 0..2

  bool check(std::string* why) const;
  bool natural() const { return !beads && !lip_makeup; }  // a bare face
};

struct SpeakerParams;  // sim/speaker_params.hpp

class Speaker {
 public:
  explicit Speaker(const SpeakerOptions& options);
  ~Speaker();
  Speaker(const Speaker&) = delete;
  Speaker& operator=(const Speaker&) = delete;

  // Poses the head: the full mesh (skin with texture, lips, inner mouth cavity, teeth, tongue
  // tip, eyes, beads) and the point_count() truth points, both in the head frame (mm). `mesh`
  // topology and textures are identical for every call, only positions/normals/colors change.
  void pose(const Articulators& a, Mesh* mesh, PointArray* points_in_head) const;

  int bead_count() const;   // K
  int point_count() const;  // K + 32
  // This speaker's point names: "B01".."BK", "L01".."L30", "UT", "LT".
  const std::vector<std::string>& names() const;
  // True for this speaker's rigid beads (first in the order); false for lips and incisors.
  const std::vector<bool>& rigid() const;
  const SpeakerOptions& options() const;
  // The drawn parameters (sim/speaker_params.hpp), the base ones for id 0.
  const SpeakerParams& params() const;
  // False only for the base speaker with its 32 fixed beads (the truth then has no `speaker`).
  bool described() const;

  // The base speaker's 64 names in the fixed order model/ uses: "B01".."B32", "L01".."L30",
  // "UT", "LT" (any speaker with 32 beads uses the same names).
  static const std::vector<std::string>& point_names();
  // The base speaker's rigid flags (B01..B10: nose, forehead, temple, upper cheek). Size 64.
  static const std::vector<bool>& rigid_points();
  // Names for `beads` beads.
  static std::vector<std::string> point_names(int beads);

  struct Impl;  // opaque (sim/speaker.cpp)

 private:
  Impl* impl_;
};

}  // namespace mother::sim
