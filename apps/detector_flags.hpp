// apps/detector_flags.hpp — the corner-refinement flags `mother calibrate` and `mother tags`
// share (--no-refine, --no-occlusion-check, --no-grid: each turns one step of the AprilTag
// corner refinement off, for comparison), and their effect on calib::DetectorOptions.
//
//   add_corner_refinement_flags(cmd, &o->refinement, "Keep tags ... (for comparison)");
//   ...
//   calib::DetectorOptions dopt = o.refinement.apply(o.detector);
#pragma once

#include <CLI/CLI.hpp>

#include "calib/detect.hpp"

namespace mother::apps {

struct CornerRefinementFlags {
  bool no_refine = false;     // --no-refine: apriltag's corners as they are
  bool no_grid = false;       // --no-grid: the black border's edges only
  bool no_occlusion = false;  // --no-occlusion-check: partly hidden tags not flagged

  // `d` with refine_corners, refine_grid and check_occlusion set from the flags.
  calib::DetectorOptions apply(calib::DetectorOptions d) const;
};

// Adds --no-refine, --no-occlusion-check and --no-grid, in that order. The commands word
// --no-occlusion-check for what they do with the flagged tags: `occlusion_help`.
void add_corner_refinement_flags(CLI::App* cmd, CornerRefinementFlags* f,
                                 const char* occlusion_help);

}  // namespace mother::apps
