// Corner refinement (calib/corner_refine.hpp): on tags rendered with exact area sampling under
// perspective, the refined corners are within a few hundredths of a pixel, in the direct and in
// the (flipped) mirror view, and better than apriltag's own; the gamma matters; bad starts are
// refused without touching the corners.
#include "calib/corner_refine.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "calib/detect.hpp"
#include "tests/calib/tag_render_util.hpp"

namespace mother::calib {
namespace {

using synth::corner_error;
using synth::Err;
using synth::quad;
using synth::render_tag;

TEST(CornerRefine, AccurateUnderPerspectiveInBothViewsAndBetterThanApriltag) {
  DetectorOptions on, off;
  on.linearize_gamma = off.linearize_gamma = 1;  // linear renders
  on.refine_gamma = 1;
  off.refine_corners = false;
  TagDetector det_on(on), det_off(off);
  const capture::MirrorSplit split(capture::SplitGeometry::halves(640, 480));
  double ss_on = 0, ss_off = 0, worst_on = 0;
  int n = 0;
  // Near axis-aligned and rolled, big and mirror-small, keystoned, at odd sub-pixel phases.
  const double rolls[] = {0.003, 0.21, -0.6}, sides[] = {38.3, 21.7}, keys[] = {0, 0.12};
  for (double roll : rolls)
    for (double side : sides)
      for (double key : keys)
        for (int mirror = 0; mirror < 2; ++mirror) {
          const cv::Point2d ctr(150.37 + 13.1 * roll, 230.81 - 7 * key);
          const std::array<cv::Point2d, 4> c = quad(ctr, side, roll, key);
          cv::Mat view = render_tag(5, c, 320, 480, 1), frame(480, 640, CV_8U, cv::Scalar(225));
          std::array<cv::Point2d, 4> want = c;
          if (mirror) {
            cv::flip(view, view, 1);  // what the mirror shows
            for (cv::Point2d& p : want) p.x = 320 + 319 - p.x;
          }
          view.copyTo(frame(cv::Rect(mirror ? 320 : 0, 0, 320, 480)));
          const auto a = det_on.detect_views(frame, split), b = det_off.detect_views(frame, split);
          ASSERT_EQ(a.size(), 1u) << roll << " " << side;
          ASSERT_EQ(b.size(), 1u);
          EXPECT_EQ(a[0].view, mirror ? TagView::kMirror : TagView::kDirect);
          EXPECT_TRUE(a[0].refined);
          EXPECT_FALSE(b[0].refined);
          const Err e_on = corner_error(a[0].corners, want),
                    e_off = corner_error(b[0].corners, want);
          if (std::getenv("CORNER_DEBUG"))
            std::printf(
                "roll %.3f side %.1f key %.2f mirror %d: refined %.4f (worst %.4f), "
                "apriltag %.4f\n",
                roll, side, key, mirror, e_on.rms, e_on.worst, e_off.rms);
          ss_on += e_on.rms * e_on.rms, ss_off += e_off.rms * e_off.rms, ++n;
          worst_on = std::max(worst_on, e_on.worst);
        }
  const double rms_on = std::sqrt(ss_on / n), rms_off = std::sqrt(ss_off / n);
  std::printf("corner RMS over %d tags: refined %.4f px (worst %.4f), apriltag %.4f px\n", n,
              rms_on, worst_on, rms_off);
  EXPECT_LT(rms_on, 0.02);  // measured 0.010 (apriltag 0.114)
  EXPECT_LT(worst_on, 0.07);
  EXPECT_LT(rms_on, 0.3 * rms_off);
}

// The encoding gamma must be undone: an sRGB-like image measured as if linear shows its blurred
// edge pixels too bright, so the edges move to the dark side (black squares look smaller);
// measured with its gamma it does not.
TEST(CornerRefine, GammaOfTheImageIsUndone) {
  const std::array<cv::Point2d, 4> c = quad({160.3, 240.6}, 36, 0.25, 0.05);
  const cv::Mat img = render_tag(9, c, 320, 480, 2.2);
  auto outward = [&](double gamma) {
    std::array<cv::Point2f, 4> q;
    for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(c[k]) + cv::Point2f(0.3f, -0.2f);  // a start
    EXPECT_TRUE(refine_tag_corners(linearize(img, gamma), {}, &q));
    const cv::Point2d ctr = (c[0] + c[1] + c[2] + c[3]) / 4;
    double o = 0;
    for (int k = 0; k < 4; ++k)
      o += (cv::Point2d(q[k]) - c[k]).dot((c[k] - ctr) / cv::norm(c[k] - ctr)) / 4;
    return o;
  };
  const double right = outward(2.2), wrong = outward(1.0);
  std::printf("outward bias: gamma 2.2 %.4f px, gamma 1 (wrong) %.4f px\n", right, wrong);
  EXPECT_LT(std::abs(right), 0.03);
  EXPECT_LT(wrong, -0.1);
}

// sRGB: linearize(·, 0) is the standard curve (its linear toe, then the 2.4 power).
TEST(CornerRefine, SrgbCurveIsUndone) {
  cv::Mat v(1, 4, CV_8U);
  v.at<uint8_t>(0) = 0, v.at<uint8_t>(1) = 10, v.at<uint8_t>(2) = 128, v.at<uint8_t>(3) = 255;
  const cv::Mat l = linearize(v, 0);
  EXPECT_NEAR(l.at<float>(0), 0, 1e-7);
  EXPECT_NEAR(l.at<float>(1), 10 / 255.0 / 12.92, 1e-6);
  EXPECT_NEAR(l.at<float>(2), 0.2158605, 1e-5);  // the sRGB table's value for 128
  EXPECT_NEAR(l.at<float>(3), 1, 1e-6);
}

// The step width grows with a ramp's length (2L/3 for a continuous ramp; sampled at the pixels
// and interpolated, a little more);
// a tag smeared along x (motion blur) has its sides across the motion widest.
TEST(CornerRefine, StepWidthGrowsWithTheBlurAcrossTheEdge) {
  cv::Mat ramp(40, 80, CV_32F);
  double width[3];
  int n = 0;
  for (double L : {0.0, 2.0, 3.0}) {
    for (int y = 0; y < ramp.rows; ++y)
      for (int x = 0; x < ramp.cols; ++x)
        ramp.at<float>(y, x) =
            L == 0 ? (x >= 40 ? 1.f : 0.f) : float(std::clamp((x - 39.5) / L + 0.5, 0.0, 1.0));
    double e = 0, w = 0;
    ASSERT_TRUE(edge_offset(ramp, {39.7, 20}, {1, 0}, 3, 0, 1, &e, &w));
    width[n++] = w;
  }
  std::printf("step width of ramps 0, 2, 3 px long: %.3f %.3f %.3f px\n", width[0], width[1],
              width[2]);
  EXPECT_NEAR(width[0], 2.0 / 3, 0.05);  // sampled bilinearly: a one-pixel ramp
  EXPECT_GT(width[1], width[0] + 0.6);
  EXPECT_GT(width[2], width[1] + 0.15);
  const auto c = quad({120.3, 100.6}, 40, 0.02, 0);
  cv::Mat img = render_tag(9, c, 240, 200, 1), lin, smeared;
  linearize(img, 1).copyTo(lin);
  cv::blur(lin, smeared, cv::Size(5, 1));  // 5 px of motion along x
  EdgeRefineStats sharp_st, smeared_st;
  std::array<cv::Point2f, 4> q, r;
  for (int k = 0; k < 4; ++k) q[k] = r[k] = cv::Point2f(c[k]);
  ASSERT_TRUE(refine_tag_corners(lin, {}, &q, &sharp_st));
  ASSERT_TRUE(refine_tag_corners(smeared, {}, &r, &smeared_st));
  // Sides 1-2 and 3-0 run along y: across the motion.
  for (int k = 0; k < 4; ++k) {
    const bool across = k == 1 || k == 3;
    std::printf("side %d: step width %.2f px sharp, %.2f px smeared\n", k,
                sharp_st.edge_width_px[k], smeared_st.edge_width_px[k]);
    EXPECT_LT(sharp_st.edge_width_px[k], 1.3);
    if (across)
      EXPECT_GT(smeared_st.edge_width_px[k], sharp_st.edge_width_px[k] + 1.0);
    else
      EXPECT_LT(smeared_st.edge_width_px[k], sharp_st.edge_width_px[k] + 0.3);
  }
}

// A strong barrel lens bends a big tag's edges near the frame's corner: straight lines through
// them put the corners off; with the lens (EdgeLens) the edges are fitted where they are
// straight and the corners come back.
TEST(CornerRefine, LensStraightensBentEdges) {
  const double f = 650, cx = 319.5, cy = 239.5, k1 = -0.35;
  auto distort = [&](cv::Point2d i) {  // undistorted px → image px
    const double x = (i.x - cx) / f, y = (i.y - cy) / f, s = 1 + k1 * (x * x + y * y);
    return cv::Point2d(f * x * s + cx, f * y * s + cy);
  };
  auto undistort = [&](cv::Point2d p) {
    const double xd = (p.x - cx) / f, yd = (p.y - cy) / f;
    double x = xd, y = yd;
    for (int it = 0; it < 50; ++it) {
      const double s = 1 + k1 * (x * x + y * y);
      x = xd / s, y = yd / s;
    }
    return cv::Point2d(f * x + cx, f * y + cy);
  };
  // The tag in the undistorted image, near the top-left corner, 110 px across.
  const std::array<cv::Point2d, 4> ideal = quad({118.4, 96.7}, 110, 0.15, 0.04);
  const cv::Mat flat = render_tag(3, ideal, 640, 480, 1);  // linear
  cv::Mat mx(480, 640, CV_32F), my(480, 640, CV_32F);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const cv::Point2d u = undistort({double(x), double(y)});
      mx.at<float>(y, x) = float(u.x), my.at<float>(y, x) = float(u.y);
    }
  cv::Mat flat_f, bent;
  flat.convertTo(flat_f, CV_32F, 1 / 255.0);
  cv::remap(flat_f, bent, mx, my, cv::INTER_LINEAR, cv::BORDER_REPLICATE);  // in linear light
  std::array<cv::Point2d, 4> want;
  for (int k = 0; k < 4; ++k) want[k] = distort(ideal[k]);
  EdgeLens lens{undistort, distort};
  auto refine = [&](const EdgeLens* l) {
    std::array<cv::Point2f, 4> q;
    for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(want[k]) + cv::Point2f(0.3f, -0.25f);
    EdgeRefineStats st;
    EXPECT_TRUE(refine_tag_corners(bent, {}, &q, &st, l)) << st.why_not;
    std::array<cv::Point2d, 4> got;
    for (int k = 0; k < 4; ++k) got[k] = q[k];
    return corner_error(got, want);
  };
  const Err straight = refine(nullptr), with_lens = refine(&lens);
  std::printf("bent edges: corners RMS %.4f px as straight lines, %.4f px with the lens\n",
              straight.rms, with_lens.rms);
  EXPECT_LT(with_lens.rms, 0.03);
  EXPECT_LT(with_lens.rms, 0.5 * straight.rms);
}

TEST(CornerRefine, RefusesBadStartsAndTinyTagsLeavingCornersAlone) {
  const std::array<cv::Point2d, 4> c = quad({160.3, 240.6}, 36, 0.25, 0);
  const cv::Mat lin = linearize(render_tag(9, c, 320, 480, 1), 1);
  std::array<cv::Point2f, 4> q;
  for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(c[k]) + cv::Point2f(4, 4);  // off by 5.7 px
  const std::array<cv::Point2f, 4> before = q;
  EdgeRefineStats st;
  EXPECT_FALSE(refine_tag_corners(lin, {}, &q, &st));
  EXPECT_FALSE(st.why_not.empty());
  EXPECT_EQ(q, before);
  // Cells under min_cell_px: left alone.
  const std::array<cv::Point2d, 4> t = quad({100.2, 100.7}, 9, 0.1, 0);
  for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(t[k]);
  EXPECT_FALSE(refine_tag_corners(linearize(render_tag(9, t, 320, 480, 1), 1), {}, &q, &st));
  EXPECT_NE(st.why_not.find("small"), std::string::npos);
  // A good start converges, with line residuals at the noise-free level.
  for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(c[k]) + cv::Point2f(0.4f, -0.3f);
  ASSERT_TRUE(refine_tag_corners(lin, {}, &q, &st)) << st.why_not;
  EXPECT_GT(st.points_used, 80);
  EXPECT_LT(st.line_rms_px, 0.03);
  for (int k = 0; k < 4; ++k) EXPECT_LT(cv::norm(cv::Point2d(q[k]) - c[k]), 0.05) << k;
}

TEST(CornerRefine, OptionsCheck) {
  EdgeRefineOptions o;
  std::string why;
  EXPECT_TRUE(o.check(&why));
  o.window_cells = 1.5;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("window_cells"), std::string::npos);
  DetectorOptions d;
  d.refine_gamma = 0.5;
  EXPECT_FALSE(d.check(&why));
  d.refine_gamma = 0;  // sRGB
  EXPECT_TRUE(d.check(&why)) << why;
  d = {};
  d.refine.outlier_px = 0;
  EXPECT_FALSE(d.check(&why));
}

}  // namespace
}  // namespace mother::calib
