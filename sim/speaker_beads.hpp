// sim/speaker_beads.hpp — internal to the virtual speaker: where a speaker's beads are glued.
//
//   head::BeadSkin in;  ... fill from the rest skin ...
//   std::vector<int> v = head::layout_beads(in, /*count=*/32, /*seed=*/id);
//   // v[b] = skin vertex of bead b; the first head::rigid_bead_count(32) are rigid.
//
// The base speaker (id 0) with 32 beads keeps its fixed sites (sim/speaker.cpp); every other
// speaker or bead count draws a layout: random skin vertices inside the paper's regions on the
// half of the face the mirror sees (+y, some on the midline), in fixed shares:
//   rigid (about 10 of 32, at least 5): forehead, nose (one on the ridge), temple, upper cheek;
//   moving: around the lips, cheek, chin (one on the midline), under the chin, jaw line.
// A rigid bead sits on a vertex that no articulator moves and whose neighbours none moves either
// (the posed normal, and so the bead centre, depends on them). Beads are at least
// kMinBeadSpacingMm apart on the speaker's rest skin, at least 4.5 mm from the lips' make-up,
// off the eyes, nostrils, hair and ears, and face a view (the camera or the mirror).
// Pitfall: the layout depends on the speaker's warped rest skin: the same seed on another
// speaker gives another layout.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace mother::sim::head {

inline constexpr float kMinBeadSpacingMm = 8.f;

// Rigid beads among `count`: round(count · 10 / 32), at least 5.
int rigid_bead_count(int count);

// Per skin vertex (all vectors the same size).
struct BeadSkin {
  std::vector<Eigen::Vector3f> base;     // base-head rest position (regions are defined there)
  std::vector<Eigen::Vector3f> normal;   // base-head rest normal
  std::vector<Eigen::Vector3f> speaker;  // this speaker's rest bead centre there (spacing)
  std::vector<float> cos_theta;          // column angle cosine (sim/head_shape.hpp)
  std::vector<int> valence;              // triangles using the vertex (0: not on the mesh)
  std::vector<uint8_t> rigid_ok;         // 1: it and its neighbours never move
  std::vector<float> mobility;           // largest articulator weight (0 = never moves)
  std::vector<float> lip_distance;       // from `speaker` to the lips' vermilion at rest, mm
  float hairline_mm = 0;                 // SpeakerParams::hairline_mm
  float nose_width = 1;                  // SpeakerParams::nose_width (nostril positions)
};

// Skin vertex per bead (rigid ones first). Throws std::runtime_error if the regions cannot hold
// `count` beads (a bug: 20..40 always fit).
std::vector<int> layout_beads(const BeadSkin& skin, int count, uint64_t seed);

}  // namespace mother::sim::head
