// calib/grid_refine.hpp — a tag's four corners from *all* its edges: the black square's outer
// border and every black/white boundary inside it (the border's inner side, the data bits'),
// fitted as one homography.
//
//   cv::Mat linear = calib::linearize(gray_view, 0);
//   std::array<cv::Point2f, 4> c = ...;             // refine_tag_corners' output (good to ~0.1 px)
//   calib::GridRefineStats st;
//   if (calib::refine_tag_grid(linear, {}, 8, &c, &st)) ...;   // else c is left as it was
//
// Why: four independent edge lines are exactly a homography's 8 degrees of freedom, so the
// outer border alone fixes the corners with no redundancy: each corner inherits the noise of
// two lines. A tag36h11's interior boundaries lie on lines the same homography maps; once the
// ends of each run are left out they add over half as many edge points again, and the corners
// come out more precise than from the border alone (0.026 → 0.015 px RMS on exact renders).
// Here the cells are classified from the image (sampled through the start homography, against
// black and white levels fitted as planes over the border and the white ring, which also follow
// a light gradient across the tag), every boundary between a black and a white cell is measured
// along its normal with the area method (corner_refine.hpp, same window rule), and the
// homography minimising the points' image distances to their grid lines is found by
// Gauss–Newton, outliers dropped. Then (check_border) each side of the outer border is compared
// with the fit to the rest of the tag: a side partly covered by something in front stands out.
// `mother calibrate --truth` prints the corner error vs the truth; `--no-grid` for the border
// fit alone. Measurements: docs/notes/calib.md.
//
// Inputs: a linear-light view (calib::linearize, CV_32F), the tag's 4 corners in full-frame
// pixels (centres at integers), the cells across it. Output: the corners moved in place, and
// GridRefineStats. Pure functions: no state, any thread; the caller owns every buffer.
//
// With an EdgeLens the edge points are taken to the undistorted image and the homography is
// fitted there (a plane is a homography only through a pinhole), corners mapped back.
//
// Edge bias. A camera's response is never exactly the curve `linear` undoes: the ISP's
// sharpening works on the encoded image, the white paper clips, the gamma is not sRGB. Under a
// blur these move every black/white boundary towards one side (rendered webcam: the squares
// came out 0.05–0.09 px small, which tilted the mirror by 0.25°). Along the outer border δ
// cannot be told from the tag's size; the interior boundaries face the other way (a black
// cell's two sides move apart or together), so δ is fitted with the homography where a tag has
// enough of them (min_bias_points), and held otherwise. It is one δ for boundaries whose
// surroundings differ (the outer border has white beyond the ring; interior cells have
// neighbours), so the corners keep part of the bias, more uniform from tag to tag than before:
// calibration fits what is left per view and kind of fit (calibrate.hpp, fit_edge_bias).
//
// Pitfalls: boundaries are measured only where both cells are clearly classified and the cells
// across the normal are at least min_cell_px (narrower, the blur of both sides reaches a cell's
// centre and the levels and edges drift; the rig's foreshortened mirror tags mostly keep the
// border fit); the ends of each straight run of boundary are left out (end_margin_px), where
// the blur mixes in the perpendicular edges; a tag whose border cells do not read black or
// whose ring does not read white is refused.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "calib/corner_refine.hpp"

namespace mother::calib {

struct GridRefineOptions {
  double min_cell_px = 3.5;     // 1.5..8: boundaries whose cells are narrower across them (px)
                                // are not measured; if the border's are, the tag is refused.
                                // Narrow cells' centres are lit by the blur of both sides, so
                                // the levels and edges drift (lower keeps more foreshortened
                                // tags but biases their corners)
  double window_cells = 0.5;    // 0.2..0.5: half-width of the profile window, in cells (0.5
                                // reaches both cells' centres, not the next boundary)
  double max_window_px = 3;     // 1..6: cap on that half-width
  double end_margin_px = 1.0;   // 0.5..4: left out at each end of a straight run of boundary
  double point_spacing_px = 1;  // 0.25..3: one edge point per this much boundary length
  double class_margin = 0.25;   // 0.05..0.45: a cell is black below 0.5 − margin of the way
                                // from the black to the white level, white above 0.5 + margin
  double outlier_px = 0.25;     // 0.05..2: points farther from their line after the first
                                // fit are dropped
  double max_shift_px = 0.5;    // 0.05..3: refuse if a corner moves more than this
  int iterations = 6;           // 2..30 Gauss–Newton steps
  bool check_border = true;     // refit with each border side left out in turn (4 more
                                // small fits) and report its offset (border_offset_px)
  double max_border_offset_px = 0.2;  // 0.05..2: a side of the outer border farther than this
                                      // from where the rest of the tag puts it marks the tag
                                      // occluded (detect.hpp). Sits between clear tags
                                      // (99th percentile 0.09 px) and partly hidden ones (≥ 0.23)
  bool fit_edge_bias = true;          // also fit δ, every boundary's shift towards its white side
                                      // (see "Edge bias" above); false: δ = 0
  int min_bias_points = 24;       // 8..1000: interior edge points needed to fit δ (fewer: δ held
                                  // at the caller's value, else 0)
  double max_bias_sd_px = 0.03;   // 0.002..0.2: δ's fitted standard deviation above this (px):
                                  // not pinned down, the tag is refitted with δ held
  double max_edge_bias_px = 0.4;  // 0.05..1: |δ| beyond this is not a camera's response but a
                                  // misread tag: refitted with δ held

  bool check(std::string* why) const;
};

struct GridRefineStats {
  int points_used = 0;      // edge points in the final fit
  int border_points = 0;    // ... of them on the outer border
  double rms_px = 0;        // their RMS distance to the fitted grid lines
  double max_shift_px = 0;  // largest corner move from the input
  // Each side of the outer border against the homography fitted to the rest of the tag (the
  // other three sides and the interior boundaries): the largest mean offset of one side's edge
  // points (px), and which side ("1-2": between corners 1 and 2). Tenths of a px mean something
  // covers part of that side (check_occlusion in detect.hpp).
  bool border_checked = false;  // false: no side had enough points to tell
  double border_offset_px = 0;
  std::string border_side;
  std::string why_not;  // when refine_tag_grid() returned false
  // Edge bias δ (px, > 0: boundaries moved towards white, black cells look bigger): fitted
  // (edge_bias_fitted, with its standard deviation) or the value held.
  double edge_bias_px = 0;
  double edge_bias_sd_px = 0;
  bool edge_bias_fitted = false;
};

// `corners`: the black square's 4 corners in order around it (pixel centres at integers), each
// within ~0.3 px; `cells`: cells across the black square (tag36h11: 8; a one-cell white ring
// around it is assumed). `fixed_edge_bias`: δ to hold (px) instead of fitting it — for the tags
// too small to fit their own, the median of their view's (detect.cpp). Returns false, corners
// untouched, when the tag is refused.
bool refine_tag_grid(const cv::Mat& linear, const GridRefineOptions& options, int cells,
                     std::array<cv::Point2f, 4>* corners, GridRefineStats* stats = nullptr,
                     const EdgeLens* lens = nullptr,
                     std::optional<double> fixed_edge_bias = std::nullopt);

// Moves each side of a quad (corners in order around it) `outward_px` along its outward normal
// and puts the corners where the moved sides meet: a border-only fit's corners corrected for an
// edge bias δ with outward_px = −δ.
void shift_quad_sides(std::array<cv::Point2f, 4>* corners, double outward_px);

}  // namespace mother::calib
