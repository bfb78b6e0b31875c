// model/lip_shape.hpp — a generic lip shape: where the 30 lip points sit, given four things any
// frame shows (the upper and lower lips' protrusion, the mouth width and the midline slit
// height). It gives a new speaker their lip chart (model/lips.hpp) from their own images, with
// no chart from anywhere else.
//
//   const model::LipShape& shape = model::LipShape::generic();
//   model::LipChart chart;
//   std::string why;
//   model::LipBias bias;
//   if (model::lip_chart_from_image(bgr, rig, camera_from_head, shape, {}, &chart, &bias, &why))
//     use(chart, bias);  // head frame, mm: this speaker's lips in this frame, and their bias
//
// Per lip point i (head frame, mm), P_own the protrusion of the point's own lip (corners: the
// mean of both), W the corner-to-corner width, z_s the midline slit height:
//   x = P_own + a0 + a1·W,   y = b0 + b1·W,   z = z_s + c0 + c1·W.
// Learned by least squares over the frames of reference sessions with known 3D lips
// (learn_lip_shape), from *other* speakers than the ones it measures (the table in
// model/lip_shape_generic.cpp says which, and the test that regenerates it).
// lip_chart_from_image: a first chart from the shape at typical values, then rounds of fit_lips
// (model/lips.hpp) — the fit measures the protrusions, the width and the slit in the images —
// and the shape placed at what was measured; the final chart keeps the fit's own lateral and
// height positions (seen in the direct view) and the shape's depths (the direct view cannot see
// depth off the midline; that is what the generic shape is for).
// Pitfalls: the depth of the points off the midline is the shape's, so a speaker whose lip arch
// is unusually flat or round carries that error into every frame (the paper's generic lip model
// has the same limit). The first chart must put the lips within LipOptions::margin_px and
// search_mm of where they are: the head frame's origin is the upper incisors' edge, and lips sit
// 5–15 mm in front of it on any adult face.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "model/lips.hpp"

namespace mother::model {

struct LipShape {
  // Per point L01..L30: a0, a1, b0, b1, c0, c1 (see above).
  std::array<std::array<double, 6>, kLipPoints> k{};
  double p_typical = 10, w_typical = 50, z_typical = -3;  // first placement, mm
  int frames = 0;                                         // training frames
  // LT against the lower lip: LT − (P_lo, 0, z(L22)), mean over the training frames (mm). The
  // fallback for LT's chart position when the lower teeth show too rarely (model/jaw_chart.hpp).
  std::array<double, 3> lt_offset{};
  Eigen::Vector3d lt_from(const LipChart& lips) const;
  static const LipShape& generic();
  // The 30 points for the given features (mm).
  LipChart place(double p_up, double p_lo, double width, double z_slit) const;
};

// The features of a chart (or of true lips) as the shape defines them: P_up = x(L26),
// P_lo = x(L29), W = y(L02) − y(L01), z_s = (z(L17) + z(L22)) / 2.
void lip_shape_features(const LipChart& lips, double* p_up, double* p_lo, double* width,
                        double* z_slit);

// Least squares over the frames (≥ 8); lt (same size, or empty: no LT offset) their LT.
bool learn_lip_shape(const std::vector<LipChart>& frames, const std::vector<Eigen::Vector3d>& lt,
                     LipShape* out, std::string* why);

// The speaker's lip chart in this frame, from the images alone (see above); rounds ≥ 1.
bool lip_chart_from_image(const cv::Mat& bgr, const calib::Rig& rig,
                          const Eigen::Matrix4d& camera_from_head, const LipShape& shape,
                          const LipOptions& options, LipChart* out, LipBias* bias, std::string* why,
                          int rounds = 6);

}  // namespace mother::model
