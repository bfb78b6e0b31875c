// model/incisors.hpp — the lower incisors' edge midpoint LT of a frame (UT is the head frame's
// origin by definition, see model/measure.hpp).
//
//   model::JawChart jc;  model::jaw_chart_from(chart_points, &jc);   // chin beads + LT of a chart
//   Eigen::Vector3d lt_pred;
//   model::predict_lt_from_chin(jc, frame_points, &lt_pred);          // rigid motion of the chin
//   Eigen::Vector3d lt;
//   bool seen = model::measure_lt(bgr, rig, camera_from_head, lips, lt_pred, {}, &lt);
//
// Prediction: the chart's chin beads (moving beads below the lower lip, in front of the
// condyles) follow the mandible; their rigid motion in the mid-sagittal plane (rotation about
// y, translation in x, z) from the chart to the frame carries the chart's LT. The skin near
// the lips slides with them, so the motion is the consensus of the beads that agree within
// chin_gate_mm (those that follow the bone), refitted by least squares. Measurement: where the
// lower teeth show — a bright, grey run above the lower lip's inner contour at the midline of the
// direct view — LT's image is the top of that run (sub-pixel crossing of the brightness), and LT is
// that pixel's ray cut by the plane x = predicted x (the frontal view gives y, z; depth is the
// prediction's). Frames where the teeth do not show keep the prediction, corrected by an affine
// predictor learned over the frames where they do (fit_lt_correction / apply), so the two kinds of
// frames agree on average. Pitfalls: the chin skin slides over the bone: with fewer than 3 beads in
// the consensus the fit falls back to all beads (lip rounding then drags LT forward ~1.5 mm); lips
// closed or touching the teeth hide the teeth.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/rig.hpp"
#include "model/lips.hpp"
#include "model/points.hpp"

namespace mother::model {

struct IncisorOptions {
  double chin_below_mm = 8;      // chin beads: chart z below LT's z minus this, mm (a chart
                                 // given with the reference)
  double chin_below_lip_mm = 0;  // chin beads, charts from the corpus: below the lowest point of
                                 // the lower outer lip contour by this, mm (model/jaw_chart.hpp)
  double chin_gate_mm = 1.0;     // jaw fit: a chin bead within this of the motion is an inlier.
                                 // The skin near the lips slides with them (rounding drags it
                                 // 1–2 mm): a tight gate keeps the beads that follow the bone
                                 // (wider lets the sliding skin in: LT error grows fast); a
                                 // misnamed bead is several mm off. Measured: docs/notes/model.md
  double min_brightness = 150;   // teeth pixels: min(b, g, r) at least this, 0..255
  double max_chroma = 60;        // ... and max − min at most this (white, not skin or lips)
  int min_run_px = 2;            // visible teeth: a bright run of at least this many rows
  int max_gap_px = 3;            // ... starting within this of the lower lip's inner contour
  // Off by default: on the corpus fixture the teeth run found above the lower lip raised LT's
  // error over the chin prediction alone (2.20 vs 1.89 mm RMS).
  bool measure_teeth = false;  // false: LT from the chin prediction only (no image measurement)
  double max_jump_mm = 2.5;    // a teeth measurement this far from the prediction is refused
  bool check(std::string* why) const;
};

struct JawChart {
  std::vector<int> chin;           // bead indices
  std::vector<Eigen::Vector3d> x;  // their chart positions, head frame
  Eigen::Vector3d lt = Eigen::Vector3d::Zero();
  double gate_mm = 1.0;  // jaw_from_chin's inlier gate (IncisorOptions::chin_gate_mm)
};
// Fails (false) when the chart has no LT or fewer than 3 chin beads.
bool jaw_chart_from(const PointSet& chart, const std::vector<bool>& rigid,
                    const IncisorOptions& options, JawChart* out);

// The jaw's motion from the chart to the frame (rotation about y, translation in x, z) from the
// chin beads, robust to misnamed beads (pairs propose, the largest consensus within gate_mm is
// refitted); false with fewer than 3 chin beads measured.
bool jaw_from_chin(const JawChart& chart, const PointSet& frame, Eigen::Matrix4d* frame_from_chart);
// LT carried by the chin beads' rigid motion; false with fewer than 3 chin beads measured.
bool predict_lt_from_chin(const JawChart& chart, const PointSet& frame, Eigen::Vector3d* lt);

// The lower teeth's top edge on direct-view column u (px), above the lower lip's inner contour
// at the midline (false: lips closed, or no bright run there).
bool teeth_edge_px(const cv::Mat& bgr, double u, const LipMeasurement& lips,
                   const IncisorOptions& options, cv::Point2d* px);

// LT measured in the direct view (false: the teeth do not show).
bool measure_lt(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& camera_from_head,
                const LipMeasurement& lips, const Eigen::Vector3d& lt_predicted,
                const IncisorOptions& options, Eigen::Vector3d* lt);

// Affine predictor measured ≈ A·predicted + b learned from pairs (offset only below 8 pairs,
// identity with no pair).
struct LtCorrection {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  int pairs = 0;
  Eigen::Vector3d apply(const Eigen::Vector3d& predicted) const { return A * predicted + b; }
};
LtCorrection fit_lt_correction(const std::vector<Eigen::Vector3d>& predicted,
                               const std::vector<Eigen::Vector3d>& measured);

}  // namespace mother::model
