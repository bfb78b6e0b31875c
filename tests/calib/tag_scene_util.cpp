// Photo-like pictures of many printed tags (tag_scene_util.hpp).
#include "tests/calib/tag_scene_util.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "tests/calib/tag_render_util.hpp"

namespace mother::synth {
namespace {

constexpr int kSs = 4;       // supersampling of the reflectance canvas
constexpr int kPaperPx = 8;  // paper image pixels per tag cell

using Rng = std::mt19937;
double uni(Rng& r, double a, double b) { return std::uniform_real_distribution<double>(a, b)(r); }
int uni_int(Rng& r, int a, int b) { return std::uniform_int_distribution<int>(a, b)(r); }

// Output pixel-centre coordinates → canvas pixel-centre coordinates.
cv::Matx33d canvas_from_out() {
  return {double(kSs), 0, 0.5 * kSs - 0.5, 0, double(kSs), 0.5 * kSs - 0.5, 0, 0, 1};
}

// Warps `src` (8-bit) by `canvas_from_src` onto the canvas, only over its footprint.
void paste(const cv::Mat& src, const cv::Matx33d& canvas_from_src, cv::Mat* canvas) {
  std::vector<cv::Point2f> box{{-0.5f, -0.5f},
                               {src.cols - 0.5f, -0.5f},
                               {src.cols - 0.5f, src.rows - 0.5f},
                               {-0.5f, src.rows - 0.5f}},
      out;
  cv::perspectiveTransform(box, out, cv::Mat(canvas_from_src));
  const cv::Rect r = (cv::boundingRect(out) + cv::Size(4, 4) - cv::Point(2, 2)) &
                     cv::Rect(0, 0, canvas->cols, canvas->rows);
  if (r.area() == 0) return;
  const cv::Matx33d shift(1, 0, -r.x, 0, 1, -r.y, 0, 0, 1);
  cv::Mat roi = (*canvas)(r);
  cv::warpPerspective(src, roi, cv::Mat(shift * canvas_from_src), roi.size(), cv::INTER_NEAREST,
                      cv::BORDER_TRANSPARENT);
}

// Black square corners p[0..3] of a tag of side `side` (px) at `ctr`, rolled and tilted in 3-D
// (a pinhole at 5 half-sides from the tag).
std::array<cv::Point2d, 4> tilted_quad(Rng& rng, cv::Point2d ctr, double side, double max_tilt) {
  const double roll = uni(rng, -CV_PI, CV_PI), phi = uni(rng, -CV_PI, CV_PI);
  const double tilt = uni(rng, 0, max_tilt * CV_PI / 180);
  const cv::Matx33d rz_roll(std::cos(roll), -std::sin(roll), 0, std::sin(roll), std::cos(roll), 0,
                            0, 0, 1);
  const cv::Matx33d rz_phi(std::cos(phi), -std::sin(phi), 0, std::sin(phi), std::cos(phi), 0, 0, 0,
                           1);
  const cv::Matx33d rx(1, 0, 0, 0, std::cos(tilt), -std::sin(tilt), 0, std::sin(tilt),
                       std::cos(tilt));
  const cv::Matx33d R = rz_phi * rx * rz_phi.t() * rz_roll;
  const double D = 5, f = D * side / 2;
  const double u[4] = {-1, 1, 1, -1}, v[4] = {1, 1, -1, -1};  // (x right, y down)
  std::array<cv::Point2d, 4> c;
  for (int k = 0; k < 4; ++k) {
    const cv::Vec3d X = R * cv::Vec3d(u[k], v[k], 0) + cv::Vec3d(0, 0, D);
    c[k] = ctr + cv::Point2d(f * X[0] / X[2], f * X[1] / X[2]);
  }
  return c;
}

// A table top: blotches at two scales, then boxes, discs, lines, text (linear reflectance 0..255).
void draw_clutter(Rng& rng, const PhotoConditions& c, cv::Mat* canvas) {
  const cv::Size big = canvas->size();
  cv::Mat lo(std::max(2, c.height / 60), std::max(2, c.width / 60), CV_8U),
      mid(c.height / 6, c.width / 6, CV_8U), a, b;
  cv::theRNG().state = rng();
  cv::randu(lo, 50, 200);
  cv::randu(mid, 0, 255);
  cv::resize(lo, a, big, 0, 0, cv::INTER_CUBIC);
  cv::resize(mid, b, big, 0, 0, cv::INTER_LINEAR);
  cv::addWeighted(a, 0.75, b, 0.25, 0, *canvas);
  const int shapes = c.width * c.height / 8000;
  for (int i = 0; i < shapes; ++i) {
    const cv::Point p(uni_int(rng, 0, big.width - 1), uni_int(rng, 0, big.height - 1));
    const cv::Scalar g(uni_int(rng, 0, 255));
    const int s = kSs * uni_int(rng, 4, 60);
    switch (i % 4) {
      case 0: {
        const cv::RotatedRect rr(p, cv::Size2f(s, s * uni(rng, 0.2, 1.5)), uni(rng, 0, 180));
        cv::Point2f v[4];
        rr.points(v);
        std::vector<cv::Point> q(v, v + 4);
        cv::fillConvexPoly(*canvas, q, g, cv::LINE_AA);
        break;
      }
      case 1:
        cv::circle(*canvas, p, s / 2, g, cv::FILLED, cv::LINE_AA);
        break;
      case 2:
        cv::line(*canvas, p,
                 p + cv::Point(uni_int(rng, -3 * s, 3 * s), uni_int(rng, -3 * s, 3 * s)), g,
                 kSs * uni_int(rng, 1, 4), cv::LINE_AA);
        break;
      default:
        cv::putText(*canvas, "Tag 36h11 #" + std::to_string(uni_int(rng, 0, 999)), p,
                    cv::FONT_HERSHEY_SIMPLEX, kSs * uni(rng, 0.3, 0.8), g, kSs, cv::LINE_AA);
    }
  }
}

// A tag-like square (black border, white ring, random 6×6 bits: no valid code in practice).
cv::Mat decoy_cells(Rng& rng) {
  cv::Mat m(10, 10, CV_8U, cv::Scalar(255));
  m(cv::Rect(1, 1, 8, 8)).setTo(0);
  for (int y = 2; y < 8; ++y)
    for (int x = 2; x < 8; ++x) m.at<uint8_t>(y, x) = uni_int(rng, 0, 1) ? 255 : 0;
  return m;
}

// Cells (0 black, 255 white; 10×10 with the white ring) on paper with `margin` extra paper px.
cv::Mat paper_image(const cv::Mat& cells, int margin, uint8_t ink, uint8_t paper) {
  cv::Mat big;
  cv::resize(cells, big, {}, kPaperPx, kPaperPx, cv::INTER_NEAREST);
  cv::Mat out(big.rows + 2 * margin, big.cols + 2 * margin, CV_8U, cv::Scalar(255));
  big.copyTo(out(cv::Rect(margin, margin, big.cols, big.rows)));
  cv::Mat lut(1, 256, CV_8U);
  for (int v = 0; v < 256; ++v) lut.at<uint8_t>(v) = uint8_t(ink + (paper - ink) * v / 255);
  cv::LUT(out, lut, out);
  return out;
}

// Canvas ← paper image whose black square lands on `c` (output px).
void place(const cv::Mat& paper, int margin, const std::array<cv::Point2d, 4>& c, cv::Mat* canvas) {
  // Paper pixel-centre coordinates of the black square's corners (edges at 1 and 9 cells).
  const float lo = float(margin + kPaperPx) - 0.5f, hi = float(margin + 9 * kPaperPx) - 0.5f;
  // Corners sit on pixel edges: paper edge e ↔ centre coordinate e − ½ (same on the output).
  std::vector<cv::Point2f> src{{lo, hi}, {hi, hi}, {hi, lo}, {lo, lo}}, dst;
  for (const cv::Point2d& p : c) dst.emplace_back(float(p.x), float(p.y));
  const cv::Matx33d out_from_paper(cv::getPerspectiveTransform(src, dst));
  paste(paper, canvas_from_out() * out_from_paper, canvas);
}

}  // namespace

PhotoScene render_photo(const PhotoConditions& c, unsigned seed) {
  Rng rng(seed);
  cv::Mat canvas(c.height * kSs, c.width * kSs, CV_8U);
  draw_clutter(rng, c, &canvas);
  for (int i = 0; i < c.decoys; ++i) {
    const double side = std::exp(uni(rng, std::log(c.min_side_px), std::log(c.max_side_px)));
    const cv::Point2d ctr(uni(rng, side, c.width - side), uni(rng, side, c.height - side));
    place(paper_image(decoy_cells(rng), 0, 15, 215), 0, tilted_quad(rng, ctr, side, c.max_tilt_deg),
          &canvas);
  }
  // Tags on a jittered grid, distinct random ids.
  const int cols = int(std::ceil(std::sqrt(c.tags * double(c.width) / c.height)));
  const int rows = (c.tags + cols - 1) / cols;
  const double cw = double(c.width) / cols, ch = double(c.height) / rows;
  std::vector<int> pool(587);
  std::iota(pool.begin(), pool.end(), 0);
  std::shuffle(pool.begin(), pool.end(), rng);
  PhotoScene s;
  std::vector<std::pair<int, std::array<cv::Point2d, 4>>> placed;
  for (int i = 0; i < c.tags; ++i) {
    const int id = pool[i];
    const double cell = std::min(cw, ch);
    const double max_side = std::min(c.max_side_px, cell / 1.8);
    const double side =
        std::exp(uni(rng, std::log(std::min(c.min_side_px, max_side)), std::log(max_side)));
    const double room = std::max(0.0, (cell - 1.6 * side) / 2);
    const cv::Point2d ctr((i % cols + 0.5) * cw + uni(rng, -room, room),
                          (i / cols + 0.5) * ch + uni(rng, -room, room));
    const std::array<cv::Point2d, 4> q = tilted_quad(rng, ctr, side, c.max_tilt_deg);
    const int margin = uni_int(rng, 0, 3 * kPaperPx / 2);
    const uint8_t ink = uint8_t(uni_int(rng, 8, 22)), paper = uint8_t(uni_int(rng, 200, 235));
    place(paper_image(tag_cells(id), margin, ink, paper), margin, q, &canvas);
    placed.push_back({id, q});
  }
  std::sort(placed.begin(), placed.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& p : placed) s.ids.push_back(p.first), s.corners.push_back(p.second);

  // Reflectance at the output size, then the light: a gradient and a soft shadow.
  cv::Mat small, refl;
  cv::resize(canvas, small, cv::Size(c.width, c.height), 0, 0, cv::INTER_AREA);
  small.convertTo(refl, CV_32F, 1.0 / 255);
  const double dir = uni(rng, -CV_PI, CV_PI), dx = std::cos(dir), dy = std::sin(dir);
  const double span = std::abs(dx) * c.width + std::abs(dy) * c.height;
  cv::Mat light(c.height, c.width, CV_32F);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const double t = ((x - c.width / 2.0) * dx + (y - c.height / 2.0) * dy) / span + 0.5;
      light.at<float>(y, x) = float(c.exposure * (1 - c.gradient * t));
    }
  if (c.shadow < 1) {
    cv::Mat mask(c.height, c.width, CV_32F, cv::Scalar(0));
    const cv::Point2d o(uni(rng, 0, c.width), uni(rng, 0, c.height));
    std::vector<cv::Point> poly;
    const int nv = uni_int(rng, 4, 7);
    for (int k = 0; k < nv; ++k) {
      const double a = 2 * CV_PI * (k + uni(rng, 0, 0.6)) / nv, r = uni(rng, 0.2, 0.5) * c.width;
      poly.emplace_back(int(o.x + r * std::cos(a)), int(o.y + r * std::sin(a)));
    }
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(1), cv::LINE_AA);
    cv::GaussianBlur(mask, mask, {0, 0}, uni(rng, 2, 12));
    light = light.mul(1 - (1 - c.shadow) * mask);
  }
  cv::Mat lin = refl.mul(light);
  if (c.blur_px > 0) cv::GaussianBlur(lin, lin, {0, 0}, c.blur_px);
  // sRGB encoding, sensor noise, JPEG.
  cv::Mat noise(c.height, c.width, CV_32F);
  cv::theRNG().state = rng();
  cv::randn(noise, 0, c.noise);
  cv::Mat out(c.height, c.width, CV_8U);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const double l = std::clamp(double(lin.at<float>(y, x)), 0.0, 1.0);
      const double e = l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
      out.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(255 * e + noise.at<float>(y, x));
    }
  if (c.jpeg_quality > 0) {
    std::vector<uint8_t> buf;
    cv::imencode(".jpg", out, buf, {cv::IMWRITE_JPEG_QUALITY, c.jpeg_quality});
    out = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
  }
  s.image = out;
  return s;
}

}  // namespace mother::synth
