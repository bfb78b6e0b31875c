// tests/calib/fixture_util.hpp — reading the simulator's truth for the calibration fixture
// tests: the true rig, and which tags the truth says are visible in each view of a frame.
//
//   const nlohmann::json t = nlohmann::json::parse(std::ifstream("fixtures/calib.truth.json"));
//   calib::Rig rig = testing_util::truth_rig(t);
//   for (const testing_util::VisibleTag& v : testing_util::visible_tags(t["frames"][0], rig,
//   layout))
//     ...;   // v.view, v.id, v.corners (full-frame px, detection order)
//
// Pitfalls: "visible" is geometric only (inside the view by a margin, facing the real or the
// virtual camera, inside the mirror's rectangle); the truth does not say whether the head or the
// plate hides a tag, so callers pick frames or tolerate a few misses.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "calib/detect.hpp"
#include "calib/layout.hpp"
#include "calib/rig.hpp"

namespace mother::calib::testing_util {

Rig truth_rig(const nlohmann::json& truth);

struct VisibleTag {
  TagView view = TagView::kDirect;
  int id = 0;
  std::array<cv::Point2d, 4> corners;  // true corners, full-frame px
  double facing = 0;                   // cos of the angle between tag normal and line of sight
};

// Tags of `frame` (an element of truth["frames"]) whose corners all lie `margin_px` inside their
// view, facing the (virtual) camera with cos ≥ min_facing, seen through the mirror rectangle.
std::vector<VisibleTag> visible_tags(const nlohmann::json& truth, const nlohmann::json& frame,
                                     const Rig& rig, const TargetLayout& layout,
                                     double margin_px = 2, double min_facing = 0.2);

}  // namespace mother::calib::testing_util
