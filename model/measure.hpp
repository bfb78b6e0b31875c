// model/measure.hpp — measuring the beads of a training frame in both views, labelling them,
// and the head pose from the beads rigid with the skull.
//
//   calib::Rig rig;  calib::Rig::load("rig.yaml", &rig);
//   calib::TargetLayout layout;  calib::TargetLayout::load("fixtures/target.yaml", &layout);
//   model::HeadBeads ref;                                    // beads in the head frame, named
//   model::head_beads_from_calibration("fixtures/calib.mkv", rig, layout, {}, nullptr, &ref, &log);
//   model::PointsFile pf;
//   model::measure_recording("fixtures/corpus.mkv", rig, ref, &labels, {}, "", &pf, &log);
//
// Beads: green blobs (greenness g − max(r, b) in excess of its neighbourhood, connected
// components, size and shape filters, sub-pixel centroids weighted by the excess) in each view's
// split rectangle, full-frame pixels. Matching: every direct/mirror pair is triangulated through
// the mirror rig; pairs whose reprojection residual is below max_residual_px are accepted greedily
// by increasing residual (one-to-one, ambiguous pairs refused): the residual *is* the distance to
// the mirror's epipolar curve, measured in both views. Reference: in the calibration recording the
// speaker bites the target, so camera_from_head = camera_from_target · target_from_head (target
// pose by PnP on the direct view's tag corners); the beads triangulated there, in the head frame,
// clustered over the frames, are the reference. Names: nearest bead of a template (`names_from`: a
// posture of a truth file, used for the names and rigid flags only) or, without one, sorted from
// the top of the head down. Rigid beads without a template: those above the upper-lip region (z >
// rigid_above_z_mm), forehead, nose and upper cheek, which no articulator moves. Head pose per
// frame: the rigid reference beads are matched to the frame's 3D beads by a distance-invariant
// triplet search (then all inliers, least-squares Kabsch) or from the previous frame's pose; every
// bead then goes to the head frame and is labelled by nearest neighbour to its last labelled
// position, in rounds: confident matches first, then the others predicted from their labelled
// neighbours' displacements. A bead seen in one view only is missing, never guessed. UT: the head
// frame's origin is the upper incisors' edge (the bite plate defines it), so UT is set to the
// origin in every posed frame. Pitfalls: lips and LT are not measured from images yet: those points
// are missing in the PointsFile.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "calib/layout.hpp"
#include "calib/rig.hpp"
#include "capture/status.hpp"
#include "model/points.hpp"

namespace mother::model {

struct MeasureOptions {
  double min_excess = 7;       // greenness g − max(r, b) above its 11×11 mean, grey levels
  double min_greenness = -12;  // absolute greenness floor (skin is about −20 in the mirror)
  int sat_min = 0;             // optional HSV saturation floor, 0..255 (0 = off)
  double min_area_px = 1;      // blob area range, pixels: smaller = noise, larger = not a bead
  double max_area_px = 200;
  double max_aspect = 3.5;       // blob elongation limit (ellipse axes ratio)
  double max_residual_px = 1.0;  // direct/mirror pair accepted below this RMS reprojection error
  double ambiguity_ratio = 2.5;  // ... unless a rival pair sharing a blob fits within this factor
  double rigid_gate_mm = 2.5;    // head pose: a rigid bead matches within this distance
  int min_rigid = 4;             // rigid beads needed for a head pose (≥ 3)
  double label_gate_mm = 3.0;    // labelling: first-round gate; later rounds grow by 50 %
  int label_rounds = 4;          // 1..10
  double rigid_above_z_mm = 26;  // rigid beads without a template: head-frame z above this
  double cluster_gate_mm = 2.0;  // calibration reference: same bead across frames within this
  bool check(std::string* why) const;
};

struct Blob {
  cv::Point2d px;  // full-frame pixels, sub-pixel
  double area = 0;
};
std::vector<Blob> detect_beads(const cv::Mat& bgr, const capture::PixelRect& roi,
                               const MeasureOptions& options);

struct Bead3 {
  Eigen::Vector3d x_in_camera;
  cv::Point2d direct, mirror;
  double residual_px = 0;
};
std::vector<Bead3> match_beads(const std::vector<Blob>& direct, const std::vector<Blob>& mirror,
                               const calib::Rig& rig, const MeasureOptions& options);

// Least-squares rigid transform b = T a (Kabsch/Umeyama without scale). Needs ≥ 3 points.
Eigen::Matrix4d fit_rigid(const std::vector<Eigen::Vector3d>& a,
                          const std::vector<Eigen::Vector3d>& b);

struct HeadBeads {
  std::array<Eigen::Vector3d, kBeads> x;  // head frame, mm
  std::array<bool, kBeads> valid{};
  std::vector<bool> rigid = std::vector<bool>(kPoints, false);
  int frames_used = 0;
  capture::Status save(const std::string& path) const;  // JSON
  static capture::Status load(const std::string& path, HeadBeads* out);
};

// Head pose from the rigid reference beads and a frame's 3D beads (camera frame). `guess`
// (may be null) is tried first. Returns false when fewer than min_rigid beads agree.
bool find_head_pose(const HeadBeads& ref, const std::vector<Eigen::Vector3d>& x_in_camera,
                    const Eigen::Matrix4d* guess, const MeasureOptions& options,
                    Eigen::Matrix4d* camera_from_head, int* inliers);

capture::Status head_beads_from_calibration(const std::string& recording, const calib::Rig& rig,
                                            const calib::TargetLayout& layout,
                                            const MeasureOptions& options, const Truth* names_from,
                                            HeadBeads* out, std::string* log);

// Measures every frame (labels null) or the frames of each labelled segment. draw_dir non-empty:
// one overlay PNG per measured frame.
capture::Status measure_recording(const std::string& recording, const calib::Rig& rig,
                                  const HeadBeads& ref, const Labels* labels,
                                  const MeasureOptions& options, const std::string& draw_dir,
                                  PointsFile* out, std::string* log);

}  // namespace mother::model
