// model/mirror_only.hpp — beads that only the mirror sees, and the ghost pairs they make.
//
// What: a bead on the side of the face (behind the cheek's curve for the direct camera, or
// behind the target's stem in the calibration session) shows in the mirror's profile view
// only. It is never a two-view bead, so it gets no name, but its mirror blob lies on the
// epipolar curve of a named neighbour's direct blob: the pair (neighbour's direct blob, its
// mirror blob) triangulates a few millimetres off along the neighbour's ray — a ghost that the
// labelling's 3D gates cannot tell from the real pair when the two mirror blobs are 3–5 px
// apart (on the corpus fixture: one cheek bead 2–3.4 mm deep in 94 of 102 frames).
//
//   std::vector<MirrorRay> rays;                       // calibration session, head frame
//   rays.push_back(mirror_ray(rig, blob_px, head_from_camera, frame));
//   std::vector<Eigen::Vector3d> q = locate_mirror_only(rays, frames_used, {}, &log);
//   // later, per corpus frame: label_frame(..., &q, &reference_positions) resolves ghosts
//
// Inputs: mirror blobs (full-frame px) that no direct/mirror pair used, as rays in the head
// frame (mm) of a session where the head is rigid with the skull's beads (the speaker bites the
// target) and turns. Output: the points where rays of many frames meet, head frame, mm.
// Threads: pure functions. Pitfalls: a session with too little head turn locates nothing (the
// rays must spread by min_spread_deg); a two-view bead left unmatched in some frames is found
// too and must be dropped by the caller (near a reference bead).
// Why rays: a single view has no depth, but the head turns during the calibration session, so
// one bead's mirror rays over the frames cross at the bead, as the direct rays do for the
// reference beads (model/measure.hpp).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/rig.hpp"

namespace mother::model {

struct MirrorRay {
  Eigen::Vector3d origin, direction;  // head frame, mm; direction unit
  int frame = 0;                      // the session's frame index (one ray per bead per frame)
};

// The ray, in the head frame, of the point seen at mirror_px (full-frame px) in the mirror view.
MirrorRay mirror_ray(const calib::Rig& rig, cv::Point2d mirror_px,
                     const Eigen::Matrix4d& head_from_camera, int frame);

struct MirrorOnlyOptions {
  double gate_mm = 0.6;           // a ray within this of a point supports it, mm (0.3..2: lower
                                  // refuses more noisy sightings, higher merges neighbours)
  double min_spread_deg = 3.0;    // the supporting rays' directions must spread by this, deg
  double min_frame_share = 0.15;  // a point needs rays from this share of the session's frames
  int max_points = 16;            // at most this many points are located
};

// Points where mirror rays of many frames meet (each frame counted once), strongest first.
// `known`: the session's two-view beads (head frame, mm); a meeting point within known_gate_mm
// of one is that bead's mirror blob left unpaired in some frames, not a bead of its own, and is
// skipped without using up max_points (on the corpus fixture's calibration 14 of the first 16
// points were such beads, which crowded out a real mirror-only bead).
std::vector<Eigen::Vector3d> locate_mirror_only(const std::vector<MirrorRay>& rays, int frames,
                                                const MirrorOnlyOptions& options,
                                                const std::vector<Eigen::Vector3d>& known = {},
                                                double known_gate_mm = 2.0);

}  // namespace mother::model
