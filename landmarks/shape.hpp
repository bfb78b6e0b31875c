// landmarks/shape.hpp — the 68 facial landmarks of the iBUG 300-W convention, and the few
// measures taken on them (eye distance, inner-lip gap, mouth width, normalised point error).
//
// What: a Shape is 68 points in full-image pixel coordinates, 0-based, pixel centres at integers
// (as capture/ and calib/ count pixels). Index i here is point i+1 of the iBUG numbering that
// papers, .pts files and dlib's figure use: jaw 1–17, brows 18–27, nose 28–36, eyes 37–48, outer
// lips 49–60, inner lips 61–68. The kP* constants below name the 0-based indices used here.
//
//   Shape gt;
//   Status s = read_pts("image_0001.pts", &gt);   // .pts is 1-based: read_pts subtracts 1
//   double e = normalized_mean_error(found, gt);    // ÷ gt's outer-eye-corner distance
//   double gap = inner_lip_gap(found) / inter_ocular(found);   // mouth opening, scale-free
//
// Pitfalls: .pts files (and Matlab) count pixels from 1; forgetting the −1 biases every point by
// (1, 1) px, about 0.01 of the eye distance on a 100 px face. inter_ocular() uses the eyes'
// outer corners (37 and 46), the 300-W challenge's normaliser; pupil-based normalisers give
// errors about 1.3× larger for the same points, so compare figures only with the same one.
// Why: the natural issue measures mouth opening on real videos as dlib's inner-lip gap ÷ the eye
// distance; one definition here keeps the CLI, the tests and the figures agreeing.
// Threads: plain values and pure functions.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>

#include "base/status.hpp"

namespace mother::landmarks {

using base::Status;  // the one error type of every room (base/status.hpp)

inline constexpr int kNumPoints = 68;
using Shape = std::array<cv::Point2d, kNumPoints>;

// 0-based indices (iBUG number − 1).
inline constexpr int kPEyeOuterRight = 36;  // iBUG 37: the subject's right eye, outer corner
inline constexpr int kPEyeOuterLeft = 45;   // iBUG 46: the subject's left eye, outer corner
inline constexpr int kPMouthRight = 48;     // iBUG 49: outer lip corner (subject's right)
inline constexpr int kPMouthLeft = 54;      // iBUG 55: outer lip corner (subject's left)
inline constexpr int kPInnerUpper = 61;     // iBUG 62, 63, 64: inner upper lip, left to right
inline constexpr int kPInnerLower = 65;     // iBUG 66, 67, 68: inner lower lip, right to left

// Distance between the eyes' outer corners (iBUG 37 and 46), px.
double inter_ocular(const Shape& s);
// Inner-lip gap, px: the mean distance of iBUG 62–68, 63–67 and 64–66 (each upper inner-lip point
// against the lower one facing it). 0 when the lips touch; never negative (distances).
double inner_lip_gap(const Shape& s);
// Mouth width, px: outer lip corners (iBUG 49–55).
double mouth_width(const Shape& s);
// inner_lip_gap ÷ inter_ocular (0 when the eyes coincide, a degenerate shape).
double normalized_lip_gap(const Shape& s);

// Mean Euclidean point error ÷ inter_ocular(truth): the 300-W "NME" with the outer-corner
// normaliser. NaN when truth's eye corners coincide.
double normalized_mean_error(const Shape& found, const Shape& truth);

// Reads an iBUG .pts file ("version: 1", "n_points: 68", "{", 68 lines "x y", "}"), converting
// its 1-based coordinates to 0-based. kBadInput naming the file and line on any other content.
Status read_pts(const std::string& path, Shape* shape);

// The smallest axis-aligned box holding all 68 points, px.
cv::Rect2d bounding_box(const Shape& s);

}  // namespace mother::landmarks
