// calib/report.hpp — what a calibration run tells its user: the report JSON, the plot, and (for
// simulated recordings) the figures against the simulator's truth.
//
//   calib::ReportInputs in{{"calib.mkv"}, "fixtures/target.yaml"};
//   std::string json = calib::report_json(result, in);            // see report_json() below
//   calib::write_text("calib.json", json);
//   calib::write_plot("calib.png", result);                       // per-frame errors + coverage
//   calib::TruthFigures ours, base;
//   calib::compare_with_truth("calib.truth.json", result, layout, &ours, &base);
//
// Report keys: rms_px {direct, mirror, all}, K, dist, image_size, split, mirror {normal,
// distance_mm} (plane n·x = d, d > 0, camera frame — the simulator's convention), frames_used,
// frames_rejected [{index, why}], frames [{index, rms_px, rms_direct_px, rms_mirror_px,
// tags_direct, tags_mirror, camera_from_head, camera_from_target}], coverage {direct, mirror}
// (fraction of a 10×10 grid of each view touched by corners), warnings, tags_dropped
// {near_view_edge, outliers} (single tag sightings left out), baseline {method, rms_px, K,
// K_mirror_view, dist, mirror {normal, distance_mm}, …}, start (closed-form start), and
// vs_truth {ours, baseline} when a truth file was given.
//
// Pitfalls: compare_with_truth is for simulated recordings only (it reads the simulator's truth:
// its figures go into the report, nothing else may depend on them); the report's mirror plane is
// n·x = d with d > 0 in the camera frame, the simulator's convention. The functions keep no state.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <string>
#include <vector>

#include "calib/calibrate.hpp"
#include "base/status.hpp"

namespace mother::calib {

struct ReportInputs {
  std::vector<std::string> recordings;
  std::string layout;
  std::string intrinsics;  // file the intrinsics were fixed from, or empty
};

// Errors of one calibration against the truth (simulated recordings).
struct TruthFigures {
  bool ok = false;
  double rms_px = 0;         // reprojection RMS of that method (all corners)
  double normal_deg = 0;     // angle between mirror normals
  double distance_mm = 0;    // |d − d_true|
  double focal_pct = 0;      // max(|fx/fx_true − 1|, |fy/fy_true − 1|) × 100
  double principal_px = 0;   // |c − c_true|
  double points_rms_mm = 0;  // truth points_px triangulated vs camera_from_head·points
  int points = 0;            // points triangulated (seen in both views)
  double head_rot_rms_deg = 0, head_rot_max_deg = 0;  // camera_from_head, over used frames
  double head_t_rms_mm = 0, head_t_max_mm = 0;
  int frames = 0;
};

std::string report_json(const CalibResult& r, const ReportInputs& in,
                        const TruthFigures* ours = nullptr, const TruthFigures* base = nullptr);
base::Status write_text(const std::string& path, const std::string& text);
// Per-frame RMS (direct, mirror) as bars, the baseline's figure beside ours, and the corner
// coverage of each view, as a PNG.
base::Status write_plot(const std::string& path, const CalibResult& r);
// Reads the simulator's truth JSON and measures `r` (ours) and r.baseline against it.
base::Status compare_with_truth(const std::string& truth_path, const CalibResult& r,
                                   const TargetLayout& layout, TruthFigures* ours,
                                   TruthFigures* base);
// A table of the figures, one line each, ours beside the baseline.
std::string figures_table(const TruthFigures& ours, const TruthFigures& base);

}  // namespace mother::calib
