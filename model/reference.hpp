// model/reference.hpp — the bead reference from the camera alone: names by a documented
// convention in the calibration session, and which beads are rigid with the skull, found from
// the data of the calibration and the corpus. No chart, no truth.
//
//   std::vector<model::RefBead> beads = ...;          // calibration clusters, head frame
//   model::HeadBeads ref;
//   model::name_reference(beads, &ref);               // B01.. in the naming convention
//   std::vector<std::vector<model::Bead3>> seen = ...;  // per corpus frame: match_beads()
//   model::RigidReport why;
//   base::Status s = model::find_rigid_beads(seen, rig, {}, {}, &ref, &why);  // ref.rigid
//
// Naming convention (documented for users in docs/notes/model.md): the calibration session's
// beads, in the head frame, sorted by height z, highest first (ties within 0.5 mm by depth x,
// front first); B01 is the highest bead. The head frame is the bite plate's, so the same glued
// beads get the same names in every session calibrated with the same target, whatever their
// layout. A bead the calibration does not see has no name (it is never measured).
//
// Rigid beads, from data: in the calibration session the speaker bites the target, so every bead
// is fixed in the head frame there; what tells the skull from the skin is the corpus, where the
// jaw and lips move. Seed: the upper third of the beads by height (forehead, nose, temples on any
// face) give each corpus frame a head pose (distance-invariant triplets, model/beads.cpp
// find_head_pose: a moving bead among them is an outlier), refined on their pixels in both views.
// Then every bead's calibration position is carried into every posed frame and compared with
// where the direct view sees it, in pixels: the direct view's centres are unbiased (0.05 px),
// while a triangulated depth carries the mirror's per-bead bias (up to 0.8 mm: a rigid bead
// would look moving). What counts is the scatter of those residuals about their own mean: a
// constant offset (a calibration position a little off; the pose's pitch, poorly seen by beads
// high on the face, the same in every frame) is not motion, motion differs between postures. A
// bead is rigid when its scatter is within `rigid_noise_factor` × the noise level (the median
// scatter of the seed beads) and no frame's beyond `rigid_max_factor` × that. The poses are
// refitted on the rigid set and the test repeated until the set holds.
// Pitfalls: a moving bead that moves less than the noise in every posture of the corpus is
// called rigid (it is, for this corpus); the corpus must open the jaw and round and spread the
// lips (the paper's 34 postures do). Needs MeasureOptions::min_rigid (4) rigid beads, else an
// error says so. The poses come from direct/mirror pairs (triplets of the seed): a frame needs
// four seed beads paired. Given the direct view's blobs, beads the mirror does not pair (high on
// the forehead, hidden from the mirror by the nose) are tested — and pose the head — on the
// direct view alone; without them such a face has too few rigid beads (speakers 1003 and 1007
// of scripts/zoo-figures.sh; docs/notes/speakers.md).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/measure.hpp"

namespace mother::model {

struct RefBead {
  Eigen::Vector3d x_in_head;  // mm
  int sightings = 0;          // frames of the calibration session it was seen in
};

// Names the beads by the convention above into ref (x, valid); rigid flags cleared.
// More than kBeads beads: the kBeads most often seen are kept (the others are logged).
void name_reference(std::vector<RefBead> beads, HeadBeads* ref, std::string* log = nullptr);

struct RigidOptions {
  double seed_share = 1.0 / 3;      // seed: this share of the beads, highest first (0..1)
  double gate_mm = 3.0;             // a frame's bead within this of the calibration position
                                    // is that bead (> motion of rigid beads, < bead spacing)
  double rigid_noise_factor = 3.0;  // rigid: RMS direct-view displacement ≤ this × the noise
  double rigid_max_factor = 2.0;    // ... and no frame's beyond this × that limit
  double min_noise_px = 0.05;       // noise level floor, px (noise-free data)
  double min_seen_share = 0.5;      // ... seen in at least this share of the posed frames
  // A round whose verdict leaves fewer rigid beads than this keeps the set it tested (≥ 3: a
  // pose; 4 leaves one to spare). A smaller set poses frames that a larger one could not (a pose
  // needs all but one of them), so a bead paired in only some frames falls below
  // min_seen_share and the set shrinks round by round: on a face whose rigid beads are mostly
  // seen by the direct view alone, to two, and no pose.
  int min_rigid_set = 4;
  // Pairs alone first; with fewer rigid beads than this (or none that pose the head), the test
  // again with the beads the direct view alone sees (find_rigid_beads' direct_blobs). Not
  // always: the direct view sees no motion in depth, so a cheek bead moving only in depth would
  // pass; where pairs give enough, they decide.
  int direct_below = 6;
  bool check(std::string* why) const;
};

struct RigidReport {
  std::array<int, kBeads> seen{};              // posed frames the bead was found in
  std::array<int, kBeads> seen_direct_only{};  // ... of which by the direct view alone
  std::array<double, kBeads> rms_px{};         // scatter (RMS about the mean) of the direct-view
                                        // residual of the calibration position carried by the
                                        // frame's head pose, px
  std::array<double, kBeads> max_px{};  // largest deviation from the mean residual
  std::array<bool, kBeads> rigid{};     // the verdict
  double noise_px = 0;                  // the noise level the test used (median of the seed)
  int frames_posed = 0, rounds = 0;
  int held_from = 0;            // > 0: the set of this round was kept (the next had fewer than
                                // RigidOptions::min_rigid_set beads), the number it would have had
  std::string direct_fallback;  // non-empty: why the direct-view sightings were taken too
  std::string table() const;    // one line per bead: rigid or not, and why
};

// Sets ref->rigid (beads only) from the corpus frames' matched beads (Bead3: triangulation and
// both views' centres). direct_blobs (optional, one list per frame, full-frame px): the direct
// view's blob centres; when the pairs alone give fewer than options.direct_below rigid beads,
// the test is redone with a bead no pair holds still seen — the blob nearest its projection
// within gate_mm, if no other bead projects nearer — in the test and in the pose.
base::Status find_rigid_beads(const std::vector<std::vector<Bead3>>& frames, const calib::Rig& rig,
                              const MeasureOptions& measure, const RigidOptions& options,
                              HeadBeads* ref, RigidReport* report,
                              const std::vector<std::vector<cv::Point2d>>* direct_blobs = nullptr);

// A room behind the speaker (green book spines, plants) shows as many more direct-view blobs
// than the face has beads: a warning line naming `path` and the option that filters them
// (MeasureOptions::min_skin_share) when the median frame has over 1.5 × the reference's beads;
// empty otherwise. counts: direct-view blobs per frame.
std::string background_blob_warning(const std::string& path, std::vector<int> counts,
                                    const HeadBeads& ref);

}  // namespace mother::model
