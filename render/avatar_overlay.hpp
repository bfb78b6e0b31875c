// render/avatar_overlay.hpp — the avatar's overlay (six parameter bars, fps, status text) as
// plain 2D primitives, drawn by the OpenGL window and by the CPU fallback alike, with a tiny
// built-in 5×7 bitmap font (no font packages).
//
//   render::Overlay ov;
//   render::add_parameter_bars(params, 10, 10, &ov);     // six labelled bars, ±3 SD range
//   render::add_text("25.0 FPS", 500, 10, 2, {1, 1, 0, 1}, &ov);
//   render::draw_overlay(ov, &bgr_image);                 // CPU; the GL renderer draws the same
//
// Coordinates are pixels of the image the overlay is drawn on, origin top-left, y down.
// Colours are RGBA 0–1 (alpha blends over the picture).
// Pitfalls: the font has A–Z (lower case is drawn as upper case), 0–9 and " +-.:/%_()=#<>|";
// other characters are drawn as a hollow box.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/face_model.hpp"

namespace mother::render {

struct OverlayRect {
  float x = 0, y = 0, w = 0, h = 0;  // pixels
  Eigen::Vector4f rgba{1, 1, 1, 1};
};
struct OverlayLine {
  Eigen::Vector2f a{0, 0}, b{0, 0};  // pixels
  Eigen::Vector4f rgba{1, 1, 1, 1};
};

struct Overlay {
  std::vector<OverlayRect> rects;  // drawn first, in order
  std::vector<OverlayLine> lines;  // 1 px lines, drawn after the rectangles
  void clear() {
    rects.clear();
    lines.clear();
  }
};

// Width in pixels of `text` at `scale` (each glyph 5×7 cells of scale px, 1 cell of spacing).
int text_width(const std::string& text, int scale);
constexpr int text_height(int scale) { return 7 * scale; }

// Adds the glyphs of `text` with top-left at (x, y).
void add_text(const std::string& text, float x, float y, int scale, const Eigen::Vector4f& rgba,
              Overlay* ov);

// Adds the panel of six bars (one per model::parameter_names(), value in SDs, bar ±range),
// top-left at (x, y); `scale` is the font scale. Returns the panel's height in pixels.
float add_parameter_bars(const model::Params& params, float x, float y, int scale, Overlay* ov,
                         double range = 3.0);

// Draws the overlay into a CV_8UC3 BGR image (alpha-blended, clipped).
void draw_overlay(const Overlay& ov, cv::Mat* bgr);

}  // namespace mother::render
