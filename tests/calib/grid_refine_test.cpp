// Whole-tag corner fit (calib/grid_refine.hpp): exact on noise-free renders, less noisy than the
// border-only refinement it starts from (the point of using the interior edges), unbiased, and
// it refuses tags whose border or ring do not read as such, leaving the corners alone; a border
// side partly covered is told apart from the rest of the tag.
#include "calib/grid_refine.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "calib/corner_refine.hpp"
#include "tests/calib/tag_render_util.hpp"

namespace mother::calib {
namespace {

std::array<cv::Point2d, 4> to_d(const std::array<cv::Point2f, 4>& q) {
  std::array<cv::Point2d, 4> d;
  for (int k = 0; k < 4; ++k) d[k] = q[k];
  return d;
}

// Mean corner error along the tag centre → corner direction (> 0: square found too big).
double outward(const std::array<cv::Point2d, 4>& got, const std::array<cv::Point2d, 4>& want) {
  const cv::Point2d ctr = (want[0] + want[1] + want[2] + want[3]) / 4;
  double o = 0;
  for (int k = 0; k < 4; ++k)
    o += (got[k] - want[k]).dot((want[k] - ctr) / cv::norm(want[k] - ctr));
  return o / 4;
}

TEST(GridRefine, ExactOnNoiseFreeRendersUnderPerspective) {
  const double rolls[] = {0.004, 0.37, -0.9}, sides[] = {44.2, 33.6}, keys[] = {0, 0.1};
  double ss = 0, worst = 0, more_min = 1e9, more_max = 0;
  int n = 0;
  for (double roll : rolls)
    for (double side : sides)
      for (double key : keys) {
        const auto c = synth::quad({160.41 + 9 * roll, 200.77 + 20 * key}, side, roll, key);
        const cv::Mat lin = linearize(synth::render_tag(7, c, 320, 400, 1), 1);
        std::array<cv::Point2f, 4> q;
        for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(c[k]) + cv::Point2f(0.2f, -0.15f);
        ASSERT_TRUE(refine_tag_corners(lin, {}, &q));
        GridRefineStats st;
        ASSERT_TRUE(refine_tag_grid(lin, {}, 8, &q, &st)) << st.why_not;
        // The interior boundaries are measured too: more points than on the border alone.
        EXPECT_GT(st.points_used, 1.3 * st.border_points) << roll << " " << side;
        EXPECT_LT(st.rms_px, 0.04);
        // Every side of the border lies where the rest of the tag puts it.
        EXPECT_TRUE(st.border_checked);
        EXPECT_LT(st.border_offset_px, 0.06) << st.border_side;  // measured up to 0.042
        const double more = double(st.points_used) / st.border_points - 1;
        more_min = std::min(more_min, more), more_max = std::max(more_max, more);
        const synth::Err e = synth::corner_error(to_d(q), c);
        ss += e.rms * e.rms, ++n, worst = std::max(worst, e.worst);
      }
  const double rms = std::sqrt(ss / n);
  std::printf(
      "noise-free grid fit: corner RMS %.4f px, worst %.4f px over %d tags; interior edges add "
      "%.0f-%.0f %% to the border's points\n",
      rms, worst, n, 100 * more_min, 100 * more_max);
  EXPECT_LT(rms, 0.012);
  EXPECT_LT(worst, 0.03);
}

// Sensor noise (σ = 2 grey levels, as the simulator's default) on sRGB-encoded renders: the
// whole-tag fit's corners scatter less than the border-only fit's, and neither is biased.
TEST(GridRefine, LessNoisyThanTheBorderAloneAndUnbiased) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, 2.0);
  double ss_border = 0, ss_grid = 0, out_border = 0, out_grid = 0;
  int n = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const double side = 38 + 4 * u(rng);
    const auto c = synth::quad({160 + 20 * u(rng), 200 + 20 * u(rng)}, side, 1.5 * u(rng),
                               0.08 + 0.05 * u(rng));
    cv::Mat img = synth::render_tag(trial % 20, c, 320, 400, 2.2), noisy;
    img.convertTo(noisy, CV_32F);
    for (int y = 0; y < noisy.rows; ++y)
      for (int x = 0; x < noisy.cols; ++x) noisy.at<float>(y, x) += float(noise(rng));
    noisy.convertTo(img, CV_8U);
    const cv::Mat lin = linearize(img, 2.2);
    std::array<cv::Point2f, 4> q;
    for (int k = 0; k < 4; ++k)
      q[k] = cv::Point2f(c[k]) + cv::Point2f(float(0.2 * u(rng)), float(0.2 * u(rng)));
    ASSERT_TRUE(refine_tag_corners(lin, {}, &q)) << trial;
    const auto border = to_d(q);
    GridRefineStats st;
    ASSERT_TRUE(refine_tag_grid(lin, {}, 8, &q, &st)) << trial << ": " << st.why_not;
    const auto grid = to_d(q);
    const synth::Err eb = synth::corner_error(border, c), eg = synth::corner_error(grid, c);
    ss_border += eb.rms * eb.rms, ss_grid += eg.rms * eg.rms, ++n;
    out_border += outward(border, c) / 40, out_grid += outward(grid, c) / 40;
  }
  const double rb = std::sqrt(ss_border / n), rg = std::sqrt(ss_grid / n);
  std::printf(
      "sigma 2: corner RMS border-only %.4f px, whole tag %.4f px (ratio %.2f); outward bias "
      "%+.4f / %+.4f px\n",
      rb, rg, rg / rb, out_border, out_grid);
  EXPECT_LT(rg, 0.8 * rb);
  EXPECT_LT(std::abs(out_grid), 0.01);
}

TEST(GridRefine, RefusesTagsThatDoNotReadAsATagLeavingCornersAlone) {
  const auto c = synth::quad({160.3, 200.6}, 36, 0.25, 0.05);
  cv::Mat img = synth::render_tag(9, c, 320, 400, 1);
  std::array<cv::Point2f, 4> q;
  for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(c[k]);
  // The white ring painted over on one side and a half (a dark object touching the tag).
  cv::Mat dark = img.clone();
  cv::rectangle(dark, cv::Rect(100, 140, 55, 140), cv::Scalar(25), cv::FILLED);
  const std::array<cv::Point2f, 4> before = q;
  GridRefineStats st;
  EXPECT_FALSE(refine_tag_grid(linearize(dark, 1), {}, 8, &q, &st));
  EXPECT_FALSE(st.why_not.empty());
  EXPECT_EQ(q, before);
  // Too small: the border's cells are under min_cell_px across.
  const auto t = synth::quad({100.2, 100.7}, 16, 0.1, 0);
  std::array<cv::Point2f, 4> s;
  for (int k = 0; k < 4; ++k) s[k] = cv::Point2f(t[k]);
  EXPECT_FALSE(refine_tag_grid(linearize(synth::render_tag(9, t, 320, 400, 1), 1), {}, 8, &s, &st));
  EXPECT_NE(st.why_not.find("narrow"), std::string::npos) << st.why_not;
}

// Something light (the target's own plastic wing seen past the front panel, in the simulator)
// covering the outer part of one side of the black border: the tag still decodes and its ring
// reads white, but that side's edge is measured too far in. The rest of the tag (its other sides
// and interior boundaries) shows it.
TEST(GridRefine, ABorderSidePartlyCoveredIsOffTheRestOfTheTag) {
  const auto c = synth::quad({160.3, 200.6}, 40, 0.02, 0.05);  // corners BL, BR, TR, TL
  cv::Mat img = synth::render_tag(9, c, 320, 400, 1), lit;
  img.convertTo(lit, CV_32F);
  // Exact area coverage of the half-plane x > x_cut (pixel centres at integers).
  const double x_cut = std::min(c[1].x, c[2].x) - 0.4;
  for (int y = 0; y < lit.rows; ++y)
    for (int x = 0; x < lit.cols; ++x) {
      const double cov = std::clamp(x + 0.5 - x_cut, 0.0, 1.0);
      float& v = lit.at<float>(y, x);
      v = float((1 - cov) * v + cov * 225);
    }
  lit.convertTo(img, CV_8U);
  const cv::Mat lin = linearize(img, 1);
  std::array<cv::Point2f, 4> q;
  for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(c[k]);
  ASSERT_TRUE(refine_tag_corners(lin, {}, &q));
  GridRefineStats st;
  ASSERT_TRUE(refine_tag_grid(lin, {}, 8, &q, &st)) << st.why_not;
  ASSERT_TRUE(st.border_checked);
  std::printf(
      "border side %s covered by ~0.4-1.2 px: %.3f px off the rest of the tag (limit %.2f)\n",
      st.border_side.c_str(), st.border_offset_px, GridRefineOptions{}.max_border_offset_px);
  EXPECT_EQ(st.border_side, "1-2");
  EXPECT_GT(st.border_offset_px, GridRefineOptions{}.max_border_offset_px);
}

// A camera whose response is not the curve undone (encoded with gamma 2.2 after a lens blur,
// undone as if 1.5): every boundary moves towards the dark side, the squares come out small.
// The fitted edge bias sees it and takes most of it out of the corners (the outer border's
// surroundings differ from the interior's, so one δ cannot take all: calibration fits the rest).
TEST(GridRefine, AnEdgeBiasFromTheResponseIsFittedAndMostlyRemoved) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  double out_plain = 0, out_fit = 0, bias = 0;
  const int trials = 12;
  for (int trial = 0; trial < trials; ++trial) {
    const auto c = synth::quad({160 + 20 * u(rng), 200 + 20 * u(rng)}, 38 + 4 * u(rng),
                               1.5 * u(rng), 0.08 + 0.05 * u(rng));
    cv::Mat lin_img;
    synth::render_tag(trial % 20, c, 320, 400, 1).convertTo(lin_img, CV_32F, 1 / 255.0);
    cv::GaussianBlur(lin_img, lin_img, cv::Size(), 1.2);
    cv::Mat enc(lin_img.size(), CV_8U);
    for (int y = 0; y < enc.rows; ++y)
      for (int x = 0; x < enc.cols; ++x)
        enc.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(
            255 * std::pow(std::max(0.f, lin_img.at<float>(y, x)), 1 / 2.2));
    const cv::Mat lin = linearize(enc, 1.5);
    std::array<cv::Point2f, 4> q;
    for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(c[k]) + cv::Point2f(0.15f, -0.1f);
    ASSERT_TRUE(refine_tag_corners(lin, {}, &q)) << trial;
    std::array<cv::Point2f, 4> plain = q, fit = q;
    GridRefineOptions off;
    off.fit_edge_bias = false;
    GridRefineStats st;
    ASSERT_TRUE(refine_tag_grid(lin, off, 8, &plain, &st)) << st.why_not;
    EXPECT_FALSE(st.edge_bias_fitted);
    ASSERT_TRUE(refine_tag_grid(lin, {}, 8, &fit, &st)) << st.why_not;
    ASSERT_TRUE(st.edge_bias_fitted) << trial << ": sd " << st.edge_bias_sd_px;
    out_plain += outward(to_d(plain), c) / trials, out_fit += outward(to_d(fit), c) / trials;
    bias += st.edge_bias_px / trials;
  }
  std::printf(
      "response off by gamma 2.2 vs 1.5, blur 1.2 px: outward %+.4f px plain, %+.4f with the "
      "edge bias fitted (mean delta %+.4f px)\n",
      out_plain, out_fit, bias);
  EXPECT_LT(out_plain, -0.1);  // the bias is there (-0.165 measured) ...
  EXPECT_LT(bias, -0.03);      // ... δ sees it ...
  EXPECT_LT(std::abs(out_fit), 0.7 * std::abs(out_plain));  // ... and takes most of it
}

// On exact renders there is nothing to fit: δ stays at 0 within a hundredth of a px.
TEST(GridRefine, NoEdgeBiasOnExactRenders) {
  const auto c = synth::quad({160.41, 200.77}, 40, 0.37, 0.1);
  const cv::Mat lin = linearize(synth::render_tag(7, c, 320, 400, 1), 1);
  std::array<cv::Point2f, 4> q;
  for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(c[k]);
  ASSERT_TRUE(refine_tag_corners(lin, {}, &q));
  GridRefineStats st;
  ASSERT_TRUE(refine_tag_grid(lin, {}, 8, &q, &st)) << st.why_not;
  ASSERT_TRUE(st.edge_bias_fitted);
  EXPECT_LT(std::abs(st.edge_bias_px), 0.01);
  // Held at a given value instead, the corners move by it.
  std::array<cv::Point2f, 4> held;
  for (int k = 0; k < 4; ++k) held[k] = cv::Point2f(c[k]);
  ASSERT_TRUE(refine_tag_corners(lin, {}, &held));
  ASSERT_TRUE(refine_tag_grid(lin, {}, 8, &held, &st, nullptr, 0.1));
  EXPECT_FALSE(st.edge_bias_fitted);
  EXPECT_DOUBLE_EQ(st.edge_bias_px, 0.1);
  EXPECT_LT(outward(to_d(held), c), -0.08);  // boundaries taken as 0.1 px too far out
}

TEST(GridRefine, ShiftingAQuadsSidesMovesASquaresCornersAlongItsDiagonals) {
  const auto c = synth::quad({100, 100}, 20, 0.3, 0);
  std::array<cv::Point2f, 4> q;
  for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(c[k]);
  shift_quad_sides(&q, 0.5);
  const cv::Point2d ctr = (c[0] + c[1] + c[2] + c[3]) / 4;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d moved = cv::Point2d(q[k]) - c[k], diag = c[k] - ctr;
    EXPECT_NEAR(cv::norm(moved), 0.5 * std::sqrt(2.0), 1e-4) << k;
    EXPECT_NEAR(moved.dot(diag) / cv::norm(diag), cv::norm(moved), 1e-4) << k;  // outwards
  }
}

TEST(GridRefine, OptionsCheck) {
  GridRefineOptions o;
  std::string why;
  EXPECT_TRUE(o.check(&why));
  o.window_cells = 0.8;  // would reach the next boundary
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("window_cells"), std::string::npos);
  o = {};
  o.iterations = 1;
  EXPECT_FALSE(o.check(&why));
  o = {};
  o.max_bias_sd_px = 0;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("max_bias_sd_px"), std::string::npos);
}

}  // namespace
}  // namespace mother::calib
