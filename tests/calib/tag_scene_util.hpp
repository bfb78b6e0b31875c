// tests/calib/tag_scene_util.hpp — photo-like pictures of many printed tag36h11 tags, with their
// true ids and corners, for the differential detection test (tag_differential_test.cpp).
//
//   synth::PhotoConditions c;              // 800×533, 24 tags of 12–60 px, blur, light, JPEG
//   c.blur_px = 1.5; c.jpeg_quality = 60;
//   synth::PhotoScene s = synth::render_photo(c, /*seed=*/7);
//   // s.image: 8-bit grey, sRGB-encoded like a camera's; s.ids / s.corners: the truth
//
// How: the scene is drawn in linear reflectance at 4× (a textured, cluttered table: blotches,
// boxes, lines, text, and decoy squares that look like tags but carry no code), each tag on its
// own white paper under a random 3-D tilt (perspective), area-averaged to the output size; then
// the light (a gradient across the picture and a soft-edged shadow) multiplies it, a Gaussian
// lens blur (linear light), the sRGB curve, Gaussian sensor noise and JPEG follow — the order a
// camera applies them.
//
// Pitfalls: the true corners are exact to ~1/8 px (4× nearest-neighbour tag edges), good for
// telling which tag is which, not for sub-pixel accuracy figures (tag_render_util.hpp renders
// single tags exactly). A shadow's edge may cross a tag: that is intended (real photos do it).
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

namespace mother::synth {

struct PhotoConditions {
  int width = 800, height = 533;  // output size, px
  int tags = 24;                  // tags in the picture (on a jittered grid, distinct ids)
  double min_side_px = 12;        // black-square side range, px (log-uniform)
  double max_side_px = 60;
  double max_tilt_deg = 50;  // 3-D tilt of each tag's paper (perspective), 0..70
  double blur_px = 1.0;      // lens blur σ in linear light, px (0 = none)
  double gradient = 0.5;     // light falls by this fraction across the picture, 0..0.95
  double shadow = 1.0;       // light factor inside the shadow, 0.1..1 (1 = no shadow)
  double noise = 2.0;        // sensor noise σ, encoded grey levels
  int jpeg_quality = 85;     // 1..100; 0 = no JPEG
  double exposure = 0.9;     // linear light on white paper where the light is full
  int decoys = 10;           // tag-like squares without a valid code
};

struct PhotoScene {
  cv::Mat image;                                    // CV_8UC1, sRGB-encoded
  std::vector<int> ids;                             // the tags in the picture (sorted)
  std::vector<std::array<cv::Point2d, 4>> corners;  // per ids[i]: apriltag's p[0..3], px centres
};

PhotoScene render_photo(const PhotoConditions& c, unsigned seed);

}  // namespace mother::synth
