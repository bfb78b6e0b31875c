// sim/lips.hpp — internal to the virtual speaker: the lips as two closed tubes swept from
// corner to corner along the dental arch, with a vermilion border, meeting at the corners.
//
//   head::Lips lips = head::build_lips(/*makeup=*/true, params);  // shade and bow from params
//   head::pose_lips(lips, a, jaw, positions);   // writes lips.mesh.vertex_count() positions
//
// Each tube has kLipCols columns (s = -1 at the speaker's right corner .. +1 at the left one,
// step 0.05) and a ring of kLipRing vertices round its cross-section. Ring landmarks:
// k = 0 vermilion border (outer contour), 3 most anterior point, 9 contact edge (inner
// contour), 15 inner mucosa; 18..23 lie inside the skin. Posing: the skin's mouth field, the
// jaw (lower lip with the mandible, corners half-way), then closure effort and compression:
// lips that would interpenetrate are flattened against a shared contact line.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <array>
#include <vector>

#include "sim/head_deform.hpp"
#include "sim/mesh.hpp"
#include "sim/speaker_params.hpp"

namespace mother::sim::head {

inline constexpr int kLipCols = 41;
inline constexpr int kLipRing = 24;
inline constexpr int kLipBorder = 0, kLipAnterior = 3, kLipContact = 9, kLipMucosa = 15;

struct Lips {
  Mesh mesh;                         // upper tube then lower tube, at rest
  std::vector<FaceWeights> weights;  // per vertex
  std::vector<float> closure;        // per vertex: share of the closing motion (by ring)
  std::array<int, 30> truth{};       // vertex indices of L01..L30 (see sim/speaker.cpp)

  static int index(bool lower, int col, int k) {
    return (lower ? kLipCols * kLipRing : 0) + col * kLipRing + k;
  }
  static float column_s(int col) { return -1.f + 2.f * col / (kLipCols - 1); }
};

// The lips of speaker `p` (make-up shade or, with makeup false, the speaker's own lip colour
// with a soft vermilion border; cupid's bow; width and thickness come from the warp).
Lips build_lips(bool makeup, const SpeakerParams& p = {});

// Writes the posed lip vertices (lips.mesh.vertex_count() of them) to `out`.
void pose_lips(const Lips& lips, const Articulators& a, const JawPose& jaw, Eigen::Vector3f* out);

}  // namespace mother::sim::head
