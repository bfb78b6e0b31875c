// model/beads_fit.hpp — sub-pixel bead centres by disc fits (internal to model/: used by
// detect_beads in model/beads.cpp; declared here so tests can reach the pieces).
//
//   std::vector<Blob> blobs = ...;                 // peaks with centroid centres, ROI pixels
//   refine_blobs(bgr(roi), options, &blobs);     // centres (and radii) by the disc fit
//
// Pitfalls: coordinates are the ROI's (the view's split rectangle), not full-frame pixels.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "model/measure.hpp"

namespace mother::model {

// The disc fit of every blob of one view (ROI pixels, in place): see MeasureOptions::disc_fit.
void refine_blobs(const cv::Mat& bgr_roi, const MeasureOptions& options, std::vector<Blob>* blobs);

}  // namespace mother::model
