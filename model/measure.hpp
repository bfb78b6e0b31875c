// model/measure.hpp — measuring the beads of a training frame in both views, labelling them,
// and the head pose from the beads rigid with the skull.
//
//   calib::Rig rig;  calib::Rig::load("rig.yaml", &rig);
//   calib::TargetLayout layout;  calib::TargetLayout::load("fixtures/target.yaml", &layout);
//   model::HeadBeads ref;                                    // beads in the head frame, named
//   model::head_beads_from_calibration("fixtures/calib.mkv", rig, layout, {}, &ref, &log);
//   model::PointsFile pf;
//   model::measure_recording("fixtures/corpus.mkv", rig, ref, &labels, {}, "", &pf, &log);
//
// Inputs: recordings (both views in each frame, split as the rig says), the calibrated rig, the
// bite-plane target layout, optional labels (held postures). Pixels are full-frame (centres at
// integers); 3D points are mm, in the camera frame (Bead3) or the head frame (HeadBeads, points):
// origin at the upper incisors' edge, +x forward, +y the speaker's left, +z up. Outputs: HeadBeads
// (the named reference, saved as JSON), PointsFile (per measured frame its points — beads, lips,
// UT, LT — and camera_from_head; the rigid flags), a log, optional overlay PNGs. Ownership and
// threads: the caller owns every output; the functions keep no state and start no threads: any
// thread, one call per output.
//
// Beads: green blobs (peaks of a difference of Gaussians of the greenness g − max(r, b), above an
// absolute greenness floor) in each view's split rectangle; their sub-pixel centres by a disc fit
// on the chromaticity (one radius per view, touching beads together with disc_group_fit:
// MeasureOptions::disc_fit), not a brightness-weighted centroid, which the key light pulls
// toward a bead's lit side. Matching: every direct/mirror
// pair is triangulated through the mirror rig; pairs whose reprojection residual is below
// max_residual_px are accepted greedily by increasing residual (one-to-one, ambiguous pairs
// refused): the residual *is* the distance to the mirror's epipolar curve, measured in both
// views. Reference: in the calibration recording the speaker bites the target, so
// camera_from_head = camera_from_target · target_from_head (target pose by PnP on the direct
// view's tag corners, refined on the corners of both views); the beads triangulated there, in
// the head frame, clustered over the frames, are the reference, each located where its
// direct-view rays over the session cross (the head turns; the mirror's oblique profile view
// biases a bead's depth by a few tenths of a mm, the direct view's not). Names: by height in the
// head frame, B01 the highest (model/reference.hpp); which beads are rigid is found from the
// corpus (find_rigid_beads); the labelling prior is re-based on the corpus's own chart posture,
// where beads the calibration missed are named too (model/corpus_chart.hpp). No chart from
// anywhere else. Beads the calibration's mirror sees but its direct view does not are located by
// their mirror rays (model/mirror_only.hpp): the labelling uses them to refuse the ghost pairs
// they make with a named bead's direct blob.
//
// Two passes over the recording. First, per frame: the head pose from the rigid beads
// (distance-invariant triplet search, then all inliers, Kabsch; or from the previous frame's
// pose) and every candidate direct/mirror pair in the head frame. Then the names over the whole
// corpus (model/label.hpp: propagation from the chart through the most similar postures,
// growing-gate naming per frame); a bead named in fewer than min_seen_share of the frames (at the
// edge of visibility) is left missing. Second pass: each named bead re-triangulated with the
// views weighted by their precision (mirror_weight: the mirror's profile centres are 3× noisier),
// the head pose refitted on the named rigid beads' pixels in both views (pose_from_pixels, the
// mirror weighted the same way), the points (a seen rigid bead at its reference position:
// rigid_from_reference), lips and LT. A bead seen in one view only, or not confidently named, is
// missing, never guessed. Labelled segments: a held posture's frames are averaged into its
// central frame. UT: the head frame's origin is the upper incisors' edge (the bite plate defines
// it), so UT is the origin in every posed frame. Lips (model/lips.hpp) and LT
// (model/incisors.hpp): the charts come from the corpus itself (model/corpus_chart.hpp: the lip
// chart from the generic lip shape, the median over the labelled frames; chin beads below the
// lower lip; LT from the lower teeth's rays through the jaw's motion, else the generic shape's
// LT), or from a chart given with the reference (a saved model.beads.json: the same session's
// names and charts). The chart's lower lip is carried by the jaw's motion (from the chin beads)
// before each lip fit.
//
// Why, in short: the mirror view is the weak one (profile, MJPEG-coded chroma), so depth and
// pose lean on the direct view wherever the geometry allows, and a bead is left missing rather
// than guessed. The measurements behind the options: docs/notes/model.md.
//
// Pitfalls: the beads must be the same in the calibration and corpus sessions (a bead's centre
// sits one radius off the skin); the corpus must move the jaw and lips (the rigid beads are what
// stays still); the mirror offset needs the same lights in both sessions.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "calib/layout.hpp"
#include "calib/rig.hpp"
#include "model/chroma_restore.hpp"
#include "model/incisors.hpp"
#include "model/lips.hpp"
#include "model/points.hpp"

namespace mother::model {

struct MeasureOptions {
  // Bead detection (model/beads.cpp): difference of Gaussians of the greenness g − max(r, b).
  double fine_sigma_px = 0.8;   // bead-scale smoothing, px (a mirror bead is 2–3 px wide)
  double broad_sigma_px = 3.0;  // neighbourhood-scale smoothing, px (> fine_sigma_px)
  double min_excess = 7;        // DoG response at a bead's peak, grey levels: lower = more noise
  double min_greenness = -3;    // bead-scale greenness floor (skin is about −20 in the mirror)
  int centroid_radius_px = 2;   // sub-pixel centroid window (2R+1)², 1..4
  double centroid_floor = 0.3;  // centroid weights: response minus this share of the peak, 0..1
  int min_area_px = 1;          // pixels above the floor in the window: a bead has 1..max_area
  int max_area_px = 25;
  // Sub-pixel centre by a disc fit (model/beads.cpp) instead of the weighted centroid: the key
  // light makes a bead's lit side greener (g − max(r, b) scales with brightness), which pulled
  // the centroid 0.25 px toward it. The fit is on the chromaticity 255·(g − max(r, b)) /
  // (r + g + b + 30), nearly shading-invariant, and models a flat disc blurred at the edge plus
  // a planar background (skin, lips, wall); the disc's radius is the view's median radius
  // (a first fit with a free radius per blob), pixels nearer another blob are left out.
  bool disc_fit = true;
  double disc_edge_blur_px = 0.6;   // edge blur σ of the disc, px (anti-aliasing, chroma
                                    // sharpness); 0.6 measured best of 0.5..1.3
  double disc_max_shift_px = 2.0;   // a fit moving the centre farther than this is refused
  double disc_merge_px = 1.5;       // fitted centres closer than this are one bead (keep one)
  double disc_min_radius_px = 2.2;  // a view whose median bead radius is below this keeps the
                                    // centroids (a disc that small is all edge)
  bool disc_group_fit = false;      // touching blobs fitted together (measured: centres 0.01 px
                                    // better on the corpus, but a misname on a 3 mm test face)
  // A bead is glued on the face: in the direct view of the corpus, at least this share of the
  // ring around a blob (1.8 to 3 of its radii) must be skin or blue lip make-up (YCrCb skin box
  // of Chai & Ngan, 1999: Cr 133..173, Cb 77..127; blue: b > max(r, g)). For a room behind the
  // speaker (green book spines, plants): 0.4 took a webcam render's 72 background blobs to 25
  // and its head poses from 76 to 102 of 102 frames. Off (0) by default: on the clean fixture it
  // changes which merged chin beads get named (true rig beads 0.29 -> 0.50 mm); a wood shelf
  // is skin-coloured, so below 0.4 it barely filters. 0..0.95.
  double min_skin_share = 0;
  double min_radius_share = 0.0;  // a blob whose own radius is below this share of the view's
                                  // median is a half-hidden bead: dropped (0 keeps all)
  // Triangulation of the named beads weighted by each view's precision: the weight of the
  // mirror's residuals, ≈ (σ_direct/σ_mirror)² (corpus: 0.24 and 0.70 px RMS), (0, 1]; 1 = the
  // rig's plain triangulation. Why: depth comes from the mirror's coordinate along its epipolar
  // curve either way, but the one redundant coordinate (across the curve, ≈ image rows) was
  // split evenly between the views, so the mirror's per-bead vertical biases moved the beads'
  // height. The same weight serves the head pose from pixels (pose_from_pixels), where lower
  // helps the beads and costs the lips: 0.05 is the compromise.
  double mirror_weight = 0.05;
  // The mirror view's centres are shifted by the lights' shading of the beads' spheres (the
  // profile view sees each bead lit from the side; ~0.9 mm of depth per px of shift). The
  // calibration session measures it without the truth (HeadBeads::mirror_offset_px: the median
  // of its mirror centres minus the projections of the reference beads, which come from the
  // direct rays); the named beads are re-triangulated with it subtracted (pass 2: pairing and
  // names keep the fitted centres). The gain is small (the head pose absorbs a common shift, and
  // the restored chroma removes most of it) but it costs nothing and follows the lights. Needs
  // the same lights in both sessions.
  bool mirror_offset = true;
  // The chromaticity is guided by the luma before the disc fit (model/beads_fit.cpp): window
  // radius, px (0 = off; 1 measured best), and the guided filter's eps (grey levels², 0.1..10).
  int chroma_guide_radius_px = 1;
  double chroma_guide_eps = 4;
  // MJPEG frames are decoded with their chroma restored (model/chroma_restore.hpp: sharp at the
  // luma's edges, inside every stored coefficient's quantisation interval) before beads and lips
  // are measured; iterations = 0 decodes them plainly. Why: what was left of the bead error was
  // each posture's own MJPEG coding of the mirror view (per-bead offsets up to 0.8 px at q85),
  // which averaging frames cannot remove.
  ChromaRestoreOptions jpeg_restore;
  // Pass 2: the head pose refitted on the named rigid beads' *pixels* (reference beads projected
  // into both views, the mirror's residuals weighted by mirror_weight) instead of a rigid fit
  // of their triangulations. Why: a triangulated bead's depth is its mirror centre's, and the
  // rigid beads, fixed in the image when the head holds still, keep their mirror errors (MJPEG,
  // up to 0.8 px per bead) in every posture: the 3D fit turned the head by them. The direct view
  // alone is worse: depth and yaw are ill-determined without the mirror.
  bool pose_from_pixels = true;
  // A named rigid bead's point is the reference's (its calibration position, located over the
  // whole session by its direct-view rays), not the frame's triangulation: it is rigid with the
  // skull, so in the head frame its position *is* the reference; the frame only says it is seen
  // (a rigid bead not seen stays missing).
  bool rigid_from_reference = true;
  double max_residual_px = 1.0;  // direct/mirror pair accepted below this RMS reprojection error
  double ambiguity_ratio = 2.5;  // ... unless a rival pair sharing a blob fits within this factor
  double rigid_gate_mm = 2.5;    // head pose: a rigid bead matches within this distance
  int min_rigid = 4;             // rigid beads needed for a head pose (≥ 3)
  double label_gate_mm = 2.5;    // labelling: a candidate within this of a bead's prediction
                                 // is named (< half the closest bead spacing, 5.6 mm)
  double label_ratio = 1.5;      // ... unless a rival (candidate or bead) is within this factor
  double label_sigma_mm = 12;    // labelling: a named bead's motion carries its neighbours' within
                                 // about this distance (smaller = more local deformation)
  double bead_diameter_mm = 5;   // the beads' diameter (the user knows it), mm
  // A named bead's blob closer than this share of a bead's image diameter to an unnamed bead's
  // prediction is refused (merged). 1 = the two discs overlap. Trade-off: lower names beads off
  // merged blobs (large errors), higher refuses good sightings (fewer points, some beads lost).
  double merge_share = 1.0;
  double min_seen_share = 0.25;     // a bead named in fewer than this share of the posed frames is
                                    // at the edge of visibility: left missing in all (0 keeps all)
  double min_seen_share_new = 0.7;  // ... a bead the calibration did not see (named in the
                                    // corpus's chart posture): most of the corpus, or a ghost
  // Labels given: a held posture's frames are averaged into its central frame (points within
  // average_gate_mm of the central frame's, mm). The gain is less than 1/√3: a posture's frames
  // share its own, fixed MJPEG coding, which averaging does not remove.
  bool average_segment = true;
  double average_gate_mm = 1.0;
  double cluster_gate_mm = 2.0;  // calibration reference: same bead across frames within this
  // Calibration reference from the direct-view rays of each bead over the session (the head
  // turns, so they cross: no mirror bias) instead of the mean of its triangulations, when
  // their directions spread by at least min_ray_spread_deg (RMS-like, smallest eigenvalue).
  bool reference_from_rays = true;
  double min_ray_spread_deg = 3.0;
  bool check(std::string* why) const;
};

struct Blob {
  cv::Point2d px;  // full-frame pixels, sub-pixel
  double area = 0;
  double radius_px = 0;  // the disc fit's own radius (0: not fitted), px: a merged blob's is big
};
// face_ring: refuse blobs whose surrounding ring is not the face (MeasureOptions::
// min_skin_share) — for the direct view, where the room behind the speaker shows; the mirror's
// profile view has beads at the face's edge, half ringed by the background. The corpus only:
// in the calibration session the target rings the beads near it, and a static background does
// not cluster in the head frame while the head turns.
std::vector<Blob> detect_beads(const cv::Mat& bgr, const capture::PixelRect& roi,
                               const MeasureOptions& options, bool face_ring = false);

struct Bead3 {
  Eigen::Vector3d x_in_camera;
  cv::Point2d direct, mirror;
  double residual_px = 0;
};
std::vector<Bead3> match_beads(const std::vector<Blob>& direct, const std::vector<Blob>& mirror,
                               const calib::Rig& rig, const MeasureOptions& options);

// The point seen at `direct` and `mirror` (full-frame px), from `init` (camera frame, e.g.
// rig.triangulate's), minimising |direct residual|² + mirror_weight·|mirror residual|².
Eigen::Vector3d triangulate_weighted(const calib::Rig& rig, cv::Point2d direct, cv::Point2d mirror,
                                     double mirror_weight, const Eigen::Vector3d& init);

// The pose camera_from_object minimising Σ w·|projection of x_in_object[i] − px[i]|² (w = 1
// in the direct view, mirror_weight where in_mirror[i]), Gauss–Newton from `init`. Used for
// the calibration's target pose on the tag corners of *both* views (a direct-view PnP alone
// leaves the depth ~1 mm uncertain at 0.5 m; weight 1) and for the head pose below.
Eigen::Matrix4d pose_from_pixels(const calib::Rig& rig, const Eigen::Matrix4d& init,
                                 const std::vector<Eigen::Vector3d>& x_in_object,
                                 const std::vector<cv::Point2d>& px,
                                 const std::vector<bool>& in_mirror, double mirror_weight);

// The head pose from rigid beads' pixels: camera_from_head minimising Σ |direct residual|² +
// mirror_weight·|mirror residual|² of x_in_head projected through the rig (Gauss–Newton from
// `init`, e.g. a rigid fit of the triangulations). direct[i], mirror[i]: full-frame px.
Eigen::Matrix4d head_pose_from_pixels(const calib::Rig& rig, const Eigen::Matrix4d& init,
                                      const std::vector<Eigen::Vector3d>& x_in_head,
                                      const std::vector<cv::Point2d>& direct,
                                      const std::vector<cv::Point2d>& mirror, double mirror_weight);

// Least-squares rigid transform b = T a (Kabsch/Umeyama without scale). Needs ≥ 3 points.
Eigen::Matrix4d fit_rigid(const std::vector<Eigen::Vector3d>& a,
                          const std::vector<Eigen::Vector3d>& b);

struct HeadBeads {
  std::array<Eigen::Vector3d, kBeads> x;  // head frame, mm
  std::array<bool, kBeads> valid{};
  std::vector<bool> rigid = std::vector<bool>(kPoints, false);
  // false: the rigid flags are not known yet (a calibration reference: measure_recording finds
  // them from the corpus, model/reference.hpp).
  bool rigid_known = false;
  int frames_used = 0;
  // The mirror view's shading offset (MeasureOptions::mirror_offset), px, and how many
  // sightings measured it (0: not measured, no correction).
  Eigen::Vector2d mirror_offset_px = Eigen::Vector2d::Zero();
  int mirror_offset_n = 0;
  // A chart posture given with the reference (a head-beads file a user made): the lip shape and
  // the jaw chart for LT. Without it (the normal case) measure_recording makes both from the
  // corpus itself: the lips from the generic lip shape (model/lip_shape.hpp) at its first posed
  // frame, the jaw from the chin beads and the lower teeth (model/jaw_chart.hpp).
  PointSet chart;
  bool has_chart = false;
  // Beads only the mirror saw in the calibration session, head frame, mm, at its posture
  // (model/mirror_only.hpp): never named, but the labelling uses them to tell a named bead's
  // mirror blob from theirs (ghost pairs).
  std::vector<Eigen::Vector3d> mirror_only;
  base::Status save(const std::string& path) const;  // JSON
  static base::Status load(const std::string& path, HeadBeads* out);
};

// Head pose from the rigid reference beads and a frame's 3D beads (camera frame). `guess`
// (may be null) is tried first. Returns false when fewer than min_rigid beads agree.
bool find_head_pose(const HeadBeads& ref, const std::vector<Eigen::Vector3d>& x_in_camera,
                    const Eigen::Matrix4d* guess, const MeasureOptions& options,
                    Eigen::Matrix4d* camera_from_head, int* inliers);

base::Status head_beads_from_calibration(const std::string& recording, const calib::Rig& rig,
                                         const calib::TargetLayout& layout,
                                         const MeasureOptions& options, HeadBeads* out,
                                         std::string* log);

// Measures every frame (labels null) or the frames of each labelled segment. draw_dir non-empty:
// one overlay PNG per measured frame. reference_used (may be null) receives the reference as it
// was used: rigid flags found from the corpus and, when the reference had no chart, the charts
// made from it (the first posed frame's beads, its lips, LT) — save it (HeadBeads::save) to
// measure other recordings of the same session with the same names, lips and jaw.
base::Status measure_recording(const std::string& recording, const calib::Rig& rig,
                               const HeadBeads& ref, const Labels* labels,
                               const MeasureOptions& options, const std::string& draw_dir,
                               PointsFile* out, std::string* log,
                               const LipOptions& lip_options = {},
                               const IncisorOptions& incisor_options = {},
                               HeadBeads* reference_used = nullptr);

}  // namespace mother::model
