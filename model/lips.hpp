// model/lips.hpp — the 30 lip points L01..L30 of a frame, from the blue lip contours in both
// views (after Revéret & Benoit 1998: outer and inner contours, polynomial shape).
//
//   model::LipChart chart = model::lip_chart_from(chart_points);   // a near-rest posture
//   model::LipMeasurement m;
//   if (model::fit_lips(bgr, rig, camera_from_head, chart, {}, &m)) use(m.x);  // head frame, mm
//
// The generic 3D lip model is the chart's lip shape (30 points, head frame) with its layout:
// L01/L02 corners, L03..L09 upper outer contour, L10..L14 lower outer, L15..L19 upper inner,
// L20..L24 lower inner, L25..L30 the two most anterior lines (sim/speaker.hpp documents it).
// Fit, per frame:
//  1. Blue mask: chroma (b − max(r, g)) / (r + g + b), a ratio, so shading scales it out; in a
//     window round the chart's lips projected with the frame's head pose.
//  2. Direct view: the corners are the extreme blue columns; every column between them is
//     scanned for its blue runs (top run = upper lip, bottom run = lower lip; one run = closed
//     lips, split at its least blue row); run edges are sub-pixel threshold crossings. Each
//     contour is a least-squares polynomial (degree ≤ 4) of the column, and each point is read
//     at the column the chart places it at, relative to the corners. Anterior points lie
//     between the outer and inner contour at the chart's share of the lip height.
//  3. Depth: each lip (upper, lower) is the chart's 3D shape moved along x (protrusion): the
//     shift is where the midline anterior point's direct-view ray meets the front silhouette of
//     the blue region in the mirror (profile) view; every point is then its direct-view ray cut
//     by the plane x = chart x + shift. Corners take the mean of both lips' shifts.
// Pitfalls: the chart's lip shape sets the arch depth (x of a point relative to the midline) and
// where points sit along the contours; a chart far from the speaker's lips biases them. The
// mirror silhouette is the most anterior point only when the mirror view is close to a profile.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <string>

#include "calib/rig.hpp"
#include "model/points.hpp"

namespace mother::model {

struct LipOptions {
  double min_blueness = 0.12;   // chroma (b − max(r,g))/(r+g+b) of lip pixels, 0..1 (skin < 0)
  int margin_px = 14;           // search window round the chart's projected lips, px
  int min_run_px = 2;           // a lip run is at least this many rows, px
  int poly_degree = 4;          // contour polynomial degree, 1..6
  double max_shift_mm = 14;     // protrusion search range round the chart, ± mm
  double shift_step_mm = 0.05;  // protrusion search step along the ray, mm
  bool check(std::string* why) const;
};

using LipChart = std::array<Eigen::Vector3d, kLipPoints>;  // head frame, mm
// The chart's lip points (all 30 must be valid; false otherwise).
bool lip_chart_from(const PointSet& chart, LipChart* out);

struct LipMeasurement {
  std::array<Eigen::Vector3d, kLipPoints> x;  // head frame, mm
  std::array<cv::Point2d, kLipPoints> direct_px;
  double shift_upper_mm = 0, shift_lower_mm = 0;  // protrusion relative to the chart
  // Lower inner contour at the midline in the direct view (for the incisors), px.
  cv::Point2d lower_inner_mid_px, upper_inner_mid_px;
  bool open = false;  // two blue runs at the midline (lips apart)
};

// Lip point i (0..29 = L01..L30) on the lower lip (L10..L14, L20..L24, L28..L30), the upper
// (L03..L09, L15..L19, L25..L27); the corners L01, L02 are neither.
bool lip_is_lower(int i);
bool lip_is_upper(int i);

// Shading-robust blueness of a BGR pixel.
double blueness(const cv::Vec3b& bgr);

// Direct-view pixel → the camera ray in the head frame: origin, direction (unit).
void ray_in_head(const calib::Rig& rig, const Eigen::Matrix4d& camera_from_head, cv::Point2d px,
                 Eigen::Vector3d* origin, Eigen::Vector3d* direction);

bool fit_lips(const cv::Mat& bgr, const calib::Rig& rig, const Eigen::Matrix4d& camera_from_head,
              const LipChart& chart, const LipOptions& options, LipMeasurement* out,
              std::string* why = nullptr);

}  // namespace mother::model
