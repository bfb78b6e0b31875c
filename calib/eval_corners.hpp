// calib/eval_corners.hpp — EVALUATION ONLY: how far the detected tag corners are from where the
// simulator's truth puts them (rendered recordings only): the detector's share of the error.
//
//   calib::CornerErrors e;
//   base::Status s = calib::corner_errors_vs_truth("calib.truth.json", frames, layout, &e);
//   std::cout << calib::corner_errors_table(e);   // per view: RMS, median, p95, size bias
//
// Each detection of a known tag is compared with the truth's projection of the layout's corners
// (truth rig: K, distortion, mirror; the frame's camera_from_target), corner by corner.
//
// Pitfalls: the truth does not model occlusion, so a half-hidden or view-clipped tag looks like
// a huge error: tags with a corner off by more than `outlier_px` are counted apart (`outliers`),
// not averaged in. The bias figures (mean error vector, outward) show what calibration cannot
// average away; the RMS includes sensor noise.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/calibrate.hpp"
#include "calib/layout.hpp"
#include "base/status.hpp"

namespace mother::calib {

struct CornerErrorStats {
  int corners = 0;    // corners compared (outlier tags excluded)
  int outliers = 0;   // tag sightings left out (a corner > outlier_px off)
  double rms_px = 0;  // RMS of |detected − true|
  double median_px = 0, p95_px = 0;
  double outward_px = 0;       // mean error along the tag centre → corner direction
                               // (> 0: detected squares too big)
  cv::Point2d mean_px{0, 0};   // mean error vector (a shift of every corner)
  double tag_bias_rms_px = 0;  // RMS over tags of each tag's mean corner error: the part
                               // of the error that moves a whole tag (pose-dependent)
  // The same RMS by the tag's shortest side in the image: small and foreshortened tags are
  // where the detector's error lives (bins kSideBinsPx[i] ≤ side < kSideBinsPx[i + 1]).
  static constexpr double kSideBinsPx[5] = {0, 24, 36, 48, 1e9};
  int corners_by_side[4] = {0, 0, 0, 0};
  double rms_by_side_px[4] = {0, 0, 0, 0};
  // Sightings the detector flagged partly hidden (TagDetection::occluded; calibration leaves
  // them out), counted apart from the figures above: how many, and their corners' RMS error.
  int hidden_tags = 0;
  double hidden_rms_px = 0;
};

struct CornerErrors {
  CornerErrorStats view[2];  // [direct, mirror]
  int frames = 0;            // frames matched with the truth
};

base::Status corner_errors_vs_truth(const std::string& truth_path,
                                       const std::vector<FrameTags>& frames,
                                       const TargetLayout& layout, CornerErrors* out,
                                       double outlier_px = 1.0);
std::string corner_errors_table(const CornerErrors& e);

// Diagnosis of observability: replaces every known tag's corners by the truth's projection plus
// Gaussian noise (σ = sigma_px per coordinate, deterministic for `seed`), keeping the same
// sightings. Calibrating these shows what the poses alone allow (no detector bias); the gap to
// the real detections is the detector's share. `views`: 1 direct only, 2 mirror only, 3 both
// (which view's detector bias matters).
base::Status replace_corners_with_truth(const std::string& truth_path,
                                           const TargetLayout& layout, double sigma_px,
                                           uint64_t seed, std::vector<FrameTags>* frames,
                                           int views = 3);

}  // namespace mother::calib
