// tests/calib/tag_render_util.hpp — one AprilTag (tag36h11) rendered with exact area sampling
// under perspective, for the corner refinement tests.
//
//   auto c = synth::quad({160.3, 240.6}, 36, 0.25, 0.05);   // corners p[0..3]
//   cv::Mat img = synth::render_tag(9, c, 320, 480, 2.2);   // 8-bit, encoded with gamma 2.2
//   synth::Err e = synth::corner_error(found, c);
#pragma once

#include <array>
#include <opencv2/core.hpp>

namespace mother::synth {

// tag36h11 `id`, 10×10 cells (white ring included), 0 = black, 255 = white.
cv::Mat tag_cells(int id);

// A w×h view showing tag `id` whose black square's corners p[0..3] (bottom-left, bottom-right,
// top-right, top-left; pixel centres at integers) are `c`, area-sampled (32× supersampling of
// the tag's neighbourhood: nearest-neighbour edges are exact to ±1/64 px even axis-aligned),
// light-linear levels dark..light, then encoded with `gamma` (1 = linear).
cv::Mat render_tag(int id, const std::array<cv::Point2d, 4>& c, int w, int h, double gamma,
                   double dark = 25, double light = 225);

// A tag under perspective: centre, side (px), roll (rad), keystone (fraction of the top edge
// shortened).
std::array<cv::Point2d, 4> quad(cv::Point2d ctr, double side, double roll, double keystone);

struct Err {
  double rms = 0, worst = 0;
};
Err corner_error(const std::array<cv::Point2d, 4>& got, const std::array<cv::Point2d, 4>& want);

}  // namespace mother::synth
