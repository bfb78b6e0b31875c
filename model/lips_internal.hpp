// model/lips_internal.hpp — helpers shared by the lip fit's files (model/lips.cpp,
// model/lip_mirror_depth.cpp); not part of the room's interface.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace mother::model::detail {

// Bilinear blueness (model/lips.hpp, blueness) at a sub-pixel position; −1 outside the image.
double blueness_at(const cv::Mat& bgr, cv::Point2d p);

// Sub-sample position where a profile crosses the 50 % level between the lip and its outside,
// near a run edge at sample k (rising: the run starts at k; else it ends at k), the levels taken
// within `window` samples. Returns a fractional sample index.
double crossing(const std::vector<double>& b, int k, bool rising, int window);

}  // namespace mother::model::detail
