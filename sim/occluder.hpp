// sim/occluder.hpp — an optional occluder: a hand that sweeps across the mouth for a few frames
// (scene key `occluder: {first_frame, frames}`), so trackers meet what real recordings have: a
// hand, a cup, a microphone passing in front of the lips. The truth marks the points it hides.
//
//   sim::OccluderOptions o;  o.enabled = true;  o.first_frame = 40;  o.frames = 12;
//   sim::Mesh hand = sim::build_hand_mesh(o);            // hand frame, mm
//   Eigen::Matrix4d head_from_hand;
//   if (sim::hand_pose(o, 45.0, &head_from_hand)) ...    // false outside its frames
//
// Geometry (head frame, mm): palm plane parallel to the face (y–z), `distance_mm` in front of the
// lips (x ≈ 12 + distance), centred at mouth height (z = −12); fingers point to the speaker's
// right (−y), the forearm trails from the left (+y, the mirror's side: it hides the profile too)
// and 55° down.
// Over its frames the palm centre moves from y = +220 mm (fingertips beside the face) to
// y = −120 (the forearm over the mouth), eased in and out. The hand rides with the head (it is a
// gesture toward the mouth), so a still head keeps the sweep on the mouth.
// Truth: FrameSimulator renders it with id kIdHand and lists, per frame of an occluder scene, the
// points whose pixel shows the hand in front of them (TruthFrame::hidden): such points are also
// null in points_px, as any hidden point.
// Pitfalls: frames are frame indices (sub-frames of a motion-blurred frame see the hand move);
// the hand has no texture and the skin's colour, not the face's make-up.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "sim/mesh.hpp"

namespace mother::sim {

struct OccluderOptions {
  bool enabled = false;                            // set by the scene's `occluder:` block
  int first_frame = 0;                             // first frame the hand is in, ≥ 0
  int frames = 12;                                 // frames it takes to cross, 1..10000
  double distance_mm = 40;                         // palm in front of the lips, 10..200
  std::array<float, 3> skin{0.56f, 0.37f, 0.28f};  // linear RGB albedo, 0..1

  bool check(std::string* why) const;
};

Mesh build_hand_mesh(const OccluderOptions& o);
// head_from_hand at (fractional) frame `index`; false when the hand is not in the frame.
bool hand_pose(const OccluderOptions& o, double index, Eigen::Matrix4d* head_from_hand);

}  // namespace mother::sim
