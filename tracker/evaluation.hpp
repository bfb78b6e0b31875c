// tracker/evaluation.hpp — how good a track is: against the simulator's truth, against the
// best the synthesis can do (oracle) and against doing nothing (neutral), and timing summaries.
//
//   tracker::TruthErrors e = tracker::truth_errors(model, result, truth_frame);
//   // e.points_rmse_mm: the model's 64 points from the fitted parameters and pose vs the truth's
//   //   camera_from_head · points_in_head, in camera coordinates
//   tracker::FitState oracle = tracker::oracle_state(model, truth_frame);  // model.fit(truth)
//   FitStats st = fitter.evaluate(&oracle, /*solve_gain=*/true);           // rms_oracle
//   tracker::Summary s = tracker::summarise(values);                       // mean, std, p50, p95
//   std::vector<double> t = tracker::training_rms(&fitter, model, frames, points); // rms_training
//
// Pitfalls: the oracle is the best *posture* in 3D (least-squares parameters of the true points
// at the true pose), not the minimum of the image cost: a fit can land slightly below it.
// training_rms needs the training recording's frames and their measured points and poses (a
// points.json or the corpus truth: render::load_frame_points), not the tracked recording's.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <vector>

#include "model/eval_truth.hpp"
#include "model/face_model.hpp"
#include "model/points.hpp"
#include "render/inputs.hpp"
#include "tracker/fitter.hpp"
#include "tracker/result.hpp"

namespace mother::tracker {

struct TruthErrors {
  double points_rmse_mm = 0;  // RMS 3D distance over the 64 points, camera frame
  double rot_err_deg = 0;     // angle of R_fitᵀ R_true
  double trans_err_mm = 0;    // |t_fit − t_true| (the head origin: the upper incisors' edge)
  // The same RMS over each kind of point: beads (0..kBeads), lips (kFirstLip..), incisors (UT,
  // LT); NaN when a kind has no valid point.
  double beads_rmse_mm = 0, lips_rmse_mm = 0, teeth_rmse_mm = 0;
  // What is left after the one rigid motion that best lays the fitted points on the true ones
  // (Kabsch, all valid points): the posture's error without the head pose's. A measured model
  // sits in its own head frame, so the pose absorbs that offset: points − shape is the pose.
  double shape_rmse_mm = 0;
};

TruthErrors truth_errors(const model::FaceModel& model, const model::Params& params,
                         const Eigen::Isometry3d& camera_from_head, const model::TruthFrame& t);

// The parameters that best fit the frame's true 64 points, at the true pose.
FitState oracle_state(const model::FaceModel& model, const model::TruthFrame& t);
// The neutral posture at the true pose.
FitState neutral_state(const model::TruthFrame& t);

// The paper's "optimal results on training data" (Fig. 7's limit of 10): each training frame
// synthesised at its measured posture (the model's fit of the frame's points) and head pose and
// compared with the frame exactly like a tracked frame (finest level, gain/offset per view
// solved). One RMS per frame, grey levels 0–255; `bgr[i]` is the frame of `points[i]`, whose
// camera_from_head must be set (frames without a pose are NaN).
std::vector<double> training_rms(FrameFitter* fitter, const model::FaceModel& model,
                                 const std::vector<cv::Mat>& bgr,
                                 const std::vector<render::FramePoints>& points);

struct Summary {
  int count = 0;
  double mean = 0, std = 0, median = 0, p95 = 0, max = 0;
};
Summary summarise(std::vector<double> values);  // NaNs ignored

}  // namespace mother::tracker
