// calib/corner_refine.hpp — sub-pixel refinement of an AprilTag's four outer corners on the
// full-resolution view, from its four black-border edges.
//
//   cv::Mat linear = calib::linearize(gray_view, 0);     // CV_32F, sRGB undone: linear light
//   std::array<cv::Point2f, 4> c = ...;                   // apriltag's corners, pixel centres
//   calib::EdgeRefineStats st;
//   if (calib::refine_tag_corners(linear, {}, &c, &st)) ...;  // c now on the edge lines
//
// Why: apriltag fits its quad's lines to gradient samples taken at integer (truncated) pixel
// positions, weighted by squared grey-level differences of the gamma-encoded image; the result
// is off by ~0.1 px in a way that depends on the edge's orientation and sub-pixel phase, i.e. on
// the pose — a bias calibration cannot average away. Here every edge is measured along its
// normal at many points with bilinear samples of the *linearised* image: the edge sits where
// the area under the profile says the step is, x_e = w − ∫₋ᵥʷ (I − black)/(white − black) ds,
// exact for any symmetric blur (box pixels, lens, the simulator's warp) once the window covers
// the transition; black and white are the medians of the border cell's middle and of the white
// ring's middle along that edge. A straight line is fitted to the edge points (total least
// squares, outliers dropped) and adjacent lines intersect at the corners.
//
// With an EdgeLens (the camera's K and distortion, known after a first calibration) the edge
// points are mapped to the undistorted image before the lines are fitted, and the corners back:
// the lens bends a tag's edges, and a straight line through a bent edge misplaces the corner
// (0.55 px → 0.016 px for a 110 px tag near the corner of a k1 = −0.35 frame, tested; on the
// fixtures' mild lens, k1 = −0.06 and tags ≤ 60 px, the difference is within ±0.03 mm).
//
// Pitfalls: the tag needs its white ring (one cell) — it does anyway to be detected; the window
// is half a cell, so tags under ~12 px across (cells < 1.5 px) are left as apriltag found them;
// without a lens the curvature of an edge is ignored; the response curve must be the image's
// (too low a gamma moves edges to the dark side, too high to the bright side: ±0.1 px per ±0.5
// of gamma on the fixtures).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <array>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

namespace mother::calib {

struct EdgeRefineOptions {
  double window_cells = 0.5;   // 0.2..0.9: half-width of the search window along the normal,
                               // in cells (1/8 of the black square's side). Larger averages
                               // more pixels, but must not reach the data bits beyond the
                               // one-cell border
  double max_window_px = 3;    // 1..6: cap on that half-width for big tags (blur ≪ 3 px)
  double end_margin = 0.12;    // 0.05..0.3: edge fraction left out at each end (the corners'
                               // blur mixes two edges there)
  double max_shift_px = 1.5;   // 0.2..5: keep apriltag's corners if a refined one moves more
  double min_contrast = 0.05;  // 0..1: white − black on the linear [0, 1] scale, per edge
  double outlier_px = 0.35;    // 0.05..2: edge points farther than this from the first line
                               // fit are dropped before the final fit
  double min_cell_px = 1.5;    // 0.5..5: smaller tags are not refined

  bool check(std::string* why) const;
};

struct EdgeRefineStats {
  int points_used = 0;      // edge points in the four final fits
  double line_rms_px = 0;   // RMS distance of those points to their lines
  double max_shift_px = 0;  // largest corner move from the input
  // Median step width (edge_offset's `width`, px) along each side (corner k → k + 1): motion
  // blur widens the sides across the motion.
  double edge_width_px[4] = {0, 0, 0, 0};
  std::string why_not;  // when refine_tag_corners() returned false
};

// Where a tag's edges are straight: image pixels ↔ the undistorted (pinhole) image, same K.
struct EdgeLens {
  std::function<cv::Point2d(const cv::Point2d&)> to_ideal;  // image px → undistorted px
  std::function<cv::Point2d(const cv::Point2d&)> to_image;  // undistorted px → image px
};

// Light-linear float image: v ↦ (v/255)^gamma, gamma ≥ 1 (1: just scaled to [0, 1]); gamma 0
// means the sRGB curve (webcams, the simulator).
cv::Mat linearize(const cv::Mat& gray8, double gamma);

// Bilinear sample of a CV_32F image at (x, y), pixel centres at integers; false outside.
bool sample_bilinear(const cv::Mat& im, double x, double y, double* v);

// Where a step edge crosses the line p + s·n (n unit, from the dark side to the bright side):
// *offset = s of the step, by the area under the profile normalised to levels lo..hi over a
// window of half-width w around it (re-centred once). `width` (optional): how wide the step is,
// ∫ 4 f (1 − f) over the window (f the normalised profile clamped to 0..1; a linear ramp of
// length L gives 2L/3, capped by the window): blur across the edge. False when no step lies in
// the window or the window leaves the image.
bool edge_offset(const cv::Mat& linear, const cv::Point2d& p, const cv::Point2d& n, double w,
                 double lo, double hi, double* offset, double* width = nullptr);

// Refines `corners` (4 corners of one tag's black square, in order around it, pixel centres at
// integers) on `linear` (CV_32F, from linearize). Returns false and leaves them unchanged when
// the tag is too small, an edge is too weak or too short of points, or a corner would move
// more than max_shift_px. `lens` (optional): fit the edges where they are straight.
bool refine_tag_corners(const cv::Mat& linear, const EdgeRefineOptions& options,
                        std::array<cv::Point2f, 4>* corners, EdgeRefineStats* stats = nullptr,
                        const EdgeLens* lens = nullptr);

}  // namespace mother::calib
