// model/label.hpp — naming the beads of every training frame consistently (the same bead gets
// the same name in every posture), from the candidate direct/mirror pairs of each frame.
//
//   std::vector<model::BeadFrame> frames;          // per frame: candidates in the head frame
//   frames[k].candidates = model::bead_candidates(direct_blobs, mirror_blobs, rig, hfc, options);
//   model::CorpusLabels cl = model::label_corpus(frames, ref, options);
//   int c = cl.names[k][b];                        // candidate of bead b in frame k, −1 missing
//
// Why a corpus, not a frame at a time: between the chart (the reference posture) and a wide
// open jaw the chin beads move by up to 18 mm, three times the spacing of neighbouring beads
// (5.6 mm at the closest), so no gate around the chart can name them. Between *similar*
// postures they move by a millimetre or two. So names propagate: the frame nearest to an already
// named one (robust chamfer distance between the frame's candidates and the named frame's beads)
// is named next, from that frame's positions (measured where named, predicted elsewhere), until
// every frame is named: the chain walks through posture space by small steps.
// Per frame: the unambiguous near matches are named first (a candidate within a growing gate
// of the bead's prediction, no rival candidate or bead nearly as close, one blob one bead);
// each name moves the predictions of its unnamed neighbours (weighted rigid motion of the named
// neighbours: it turns with the jaw); beads still left are moved by the jaw's rigid motion
// found among the free candidates (distance-invariant triplets) and the gates run again. Rigid
// beads are predicted at the calibration's positions. A named bead whose blob lies where an
// unnamed bead is predicted (a possible merge of two blobs) is refused. A bead not confidently
// named is MISSING — never guessed.
//
// Candidates are every direct/mirror blob pair whose triangulation residual is below
// max_residual_px: a bead at the same height as another has two candidate pairs (one a ghost
// off the face), and the assignment picks the one where a bead is expected.
// Pitfalls: a frame without a head pose has no candidates in the head frame: it stays unnamed.
// The chain can carry a misname on; the strict gates and ratio tests are what stop it.
#pragma once

#include <array>
#include <vector>

#include "model/measure.hpp"

namespace mother::model {

struct BeadCandidate {
  int direct = -1, mirror = -1;      // blob indices in each view
  Eigen::Vector3d x_in_head;         // triangulated, head frame, mm
  double residual_px = 0;            // RMS reprojection error of the pair
  cv::Point2d direct_px, mirror_px;  // the blobs' centroids, full-frame pixels
};

struct BeadFrame {
  std::vector<BeadCandidate> candidates;  // empty when the frame has no head pose
  Eigen::Matrix4d camera_from_head = Eigen::Matrix4d::Identity();
};

// Every direct/mirror pair below options.max_residual_px, in the head frame (head_from_camera).
std::vector<BeadCandidate> bead_candidates(const std::vector<Blob>& direct,
                                           const std::vector<Blob>& mirror, const calib::Rig& rig,
                                           const Eigen::Matrix4d& head_from_camera,
                                           const MeasureOptions& options);

struct CorpusLabels {
  std::vector<std::array<int, kBeads>> names;  // per frame, per bead: candidate index or −1
  std::vector<int> source;                     // per frame: frame it was named from, −1 chart
  std::vector<int> order;                      // frames in the order they were named
};

// Names every frame's candidates after the reference (rigid beads and chart posture). With the
// rig, a named bead whose blob (in either view) lies within merge_share of a bead diameter of
// an unnamed bead's predicted image is refused: the blob may be both beads merged.
CorpusLabels label_corpus(const std::vector<BeadFrame>& frames, const HeadBeads& ref,
                          const MeasureOptions& options, const calib::Rig* rig = nullptr);

// One frame: names candidates after prior positions (all kBeads; valid flags), rigid beads held
// at `prior`. Returns per bead the candidate index or −1; *predicted (may be null)
// receives the complete positions: measured where named, predicted elsewhere. With the rig
// and a reference that knows beads only the mirror sees (HeadBeads::mirror_only), a named
// bead whose direct blob also pairs with another, free mirror blob is checked against them:
// such a bead sits at a fixed offset from its named neighbour (their calibration positions),
// so of the two hypotheses — "this mirror blob is the named bead's, the mirror-only bead's is
// elsewhere" or "this blob is the mirror-only bead's, the named bead is deeper or shallower on
// its direct ray" — the one that puts both on blobs wins: the bead moves to the pair at that
// depth when it fits clearly better, and is missing when neither is clear (or the pair at that
// depth is not there).
std::array<int, kBeads> label_frame(
    const std::vector<BeadCandidate>& candidates, const std::array<Eigen::Vector3d, kBeads>& prior,
    const std::array<bool, kBeads>& valid, const std::vector<bool>& rigid,
    const MeasureOptions& options, std::array<Eigen::Vector3d, kBeads>* predicted,
    const calib::Rig* rig = nullptr,
    const Eigen::Matrix4d& camera_from_head = Eigen::Matrix4d::Identity(),
    const HeadBeads* reference = nullptr);

}  // namespace mother::model
