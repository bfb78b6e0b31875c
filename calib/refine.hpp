// calib/refine.hpp — internal pieces of calibrate() (calibrate.cpp): the per-frame working set,
// the parameter block of the joint problem, the closed-form start and the Ceres refinement.
// Not part of the calib/ API: include it only from calib/*.cpp and tests/calib.
//
//   detail::Params p{};                      // fx fy cx cy | k1 k2 p1 p2 k3 | n | d
//   detail::init_intrinsics(frames, layout, size, &p, &note);
//   detail::solve(options, false, &p, &frames, &summary);   // every frame's rms[] updated
//   int dropped = detail::drop_outlier_tags(p, options, &frames);
//
// Pitfalls: WorkFrame keeps 4 corners per tag in obj/px, in the order of ids (tag t owns
// entries 4t..4t+3): remove tags through drop_outlier_tags, which keeps the three in step.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/calibrate.hpp"
#include "calib/layout.hpp"

namespace mother::calib::detail {

struct WorkFrame {
  int index = 0;
  std::vector<cv::Point3d> obj[2];  // [direct, mirror] target corners
  std::vector<cv::Point2d> px[2];   // full-frame pixels
  std::vector<int> ids[2];          // tag id per tag (not per corner)
  std::vector<uint8_t> grid[2];     // per tag: 1 = corners from the whole-tag grid fit
                                    // (TagDetection::grid_refined), 0 = from the border alone
  std::vector<double> width[2];     // per tag: its widest side's step width, px
                                    // (TagDetection::edge_width_px; 0: not measured)
  double sharpness = 0;
  bool reflected = false;  // intrinsics only: a frame's mirror-view tags as the reflected target
                           // (obj mirrored by diag(1, −1, 1)) seen directly, in slot 0
  double pose[6] = {0, 0, 0, 0, 0, 0};  // angle-axis, t (camera_from_target)
  double rms[2] = {0, 0}, rms_all = 0;
};

struct Params {
  double intr[4];
  double dist[5];
  double n[3];
  double d;
  // Edge bias [view][kind] (view: direct, mirror; kind: border fit, grid fit), px (> 0: every
  // tag's square looks bigger by this much on each side): the camera's response (ISP
  // sharpening, clipping, gamma) shifts black/white boundaries under a blur, by an amount that
  // depends on how the corners were measured. Observable because the layout fixes the tags'
  // sides and their spacing alike; fitted when CalibOptions::fit_edge_bias.
  double bias[2][2];
  double sharp_width[2];  // per view: the 10th percentile of the tags' widths (px)
};

// Which of Params::bias applies to tag t of slot v of f (a reflected frame's slot 0 holds
// mirror-view tags).
inline double* bias_of(Params* p, const WorkFrame& f, int v, size_t t) {
  return &p->bias[f.reflected ? 1 : v][f.grid[v][t]];
}
inline double bias_of(const Params& p, const WorkFrame& f, int v, size_t t) {
  return p.bias[f.reflected ? 1 : v][f.grid[v][t]];
}

// The image shift of a tag's corner k (of its 4 px corners c[0..3], in order around it) when
// each side moves one px outwards: m with m·n_a = m·n_b = 1 for the sides' outward normals.
cv::Point2d corner_bias_direction(const cv::Point2d* c, int k);
// Where a tag corner is seen with the current parameters: its reprojection plus the view's edge
// bias along corner_bias_direction of the observed quad (f.px[view], corner i).
cv::Point2d predict_corner(const Params& p, const WorkFrame& f, int view, size_t i);

// Coverage below which the intrinsics are poorly observed (direct, mirror fraction of the 10×10
// grid): the rendered session with 27 % / 14 % had 6.7 px principal point and 0.43 % focal errors.
constexpr double kLowCoverage[2] = {0.4, 0.25};

// Reprojection of one corner of the target (target frame) with the current parameters.
cv::Point2d reproject(const Params& p, const double* pose, const cv::Point3d& X, bool mirror);
// Per-view and overall RMS of one frame into f->rms, f->rms_all.
void frame_rms(const Params& p, WorkFrame* f);
// One robust joint solve over all frames (intrinsics constant when fix_intrinsics).
void solve(const CalibOptions& opt, bool fix_intrinsics, Params* p, std::vector<WorkFrame>* frames,
           std::string* summary);
// Standard deviations of the solution (1σ), from the Jacobian at the solution (Gauss–Newton
// covariance, Ceres) scaled by the residuals' own σ̂: what the same session with fresh noise would
// scatter by. It ignores biases (a corner detector's pose-dependent error) and the Huber loss.
bool estimate_uncertainty(const CalibOptions& opt, bool fix_intrinsics, Params p,
                          std::vector<WorkFrame> frames, Uncertainty* u);
// Drops single tags (4 corners) whose reprojection RMS is far above the typical tag's. Returns
// how many.
int drop_outlier_tags(const Params& p, const CalibOptions& opt, std::vector<WorkFrame>* frames);
// Weight of a tag's corner residuals (its 4 corners from c[0]): 1 for tags whose shortest side
// is at least full_weight_side_px, falling as (side / that)² below (a corner's σ grows about as
// 1/side² there, measured on the fixture: 0.03 px at ≥ 32 px, 0.06 at 16–24, 0.1–0.25 below).
double tag_weight(const CalibOptions& opt, const cv::Point2d* c);
// Weight of a tag's corners for its blur: 1 / (1 + (excess / scale)²), excess = its width less
// the view's sharp_width (px), scale = CalibOptions::blur_weight_px; 1 when off or unmeasured.
double blur_weight(double width, double sharp_width, double scale);
// Drops sightings whose tag is seen more obliquely than max_deg (its normal vs the line of
// sight, in the direct view or through the mirror). Returns how many.
int drop_oblique_tags(const Params& p, const TargetLayout& layout, double max_deg,
                      std::vector<WorkFrame>* frames);
double median(std::vector<double> v);
std::string fmt(double x, int prec = 3);
// Intrinsics start: cv::calibrateCamera on the largest coplanar tag group seen directly per frame.
bool init_intrinsics(const std::vector<WorkFrame>& frames, const TargetLayout& layout,
                     cv::Size size, Params* p, std::string* note);
// PnP (SQPnP + LM refinement) with the current intrinsics; false unless in front of the camera.
bool pnp(const std::vector<cv::Point3d>& obj, const std::vector<cv::Point2d>& px, const Params& p,
         Eigen::Matrix4d* pose);
void pose_to_params(const Eigen::Matrix4d& T, double* pose);
Eigen::Matrix4d params_to_pose(const double* pose);
// Fraction of the 10×10 grid of view rectangle `r` touched by the frames' corners of `view`.
double coverage(const std::vector<WorkFrame>& frames, int view, const capture::PixelRect& r);

}  // namespace mother::calib::detail
