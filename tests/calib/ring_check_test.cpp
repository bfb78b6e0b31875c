// White-ring occlusion test (calib/ring_check.hpp): clear tags pass under perspective, noise and
// a light gradient; a dark object over part of the ring is caught and named; tags too small to
// sample are not judged.
#include "calib/ring_check.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "calib/corner_refine.hpp"
#include "tests/calib/tag_render_util.hpp"

namespace mother::calib {
namespace {

std::array<cv::Point2f, 4> to_f(const std::array<cv::Point2d, 4>& c) {
  std::array<cv::Point2f, 4> f;
  for (int k = 0; k < 4; ++k) f[k] = cv::Point2f(c[k]);
  return f;
}

// σ = 2 grey levels of noise on an 8-bit image.
cv::Mat noisy(const cv::Mat& img, std::mt19937* rng) {
  std::normal_distribution<double> noise(0, 2.0);
  cv::Mat f, out;
  img.convertTo(f, CV_32F);
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) f.at<float>(y, x) += float(noise(*rng));
  f.convertTo(out, CV_8U);
  return out;
}

TEST(RingCheck, ClearTagsPassUnderPerspectiveNoiseAndALightGradient) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const double side = 34 + 10 * u(rng);
    const auto c = synth::quad({160 + 20 * u(rng), 200 + 20 * u(rng)}, side, 1.5 * u(rng),
                               0.1 + 0.08 * u(rng));
    cv::Mat lin = linearize(noisy(synth::render_tag(trial % 20, c, 320, 400, 2.2), &rng), 2.2);
    if (trial % 2) {  // light falling off by 30 % across the view
      for (int y = 0; y < lin.rows; ++y)
        for (int x = 0; x < lin.cols; ++x) lin.at<float>(y, x) *= float(1 - 0.3 * x / lin.cols);
    }
    RingCheckStats st;
    EXPECT_TRUE(white_ring_clear(lin, {}, 8, to_f(c), &st)) << trial << ": " << st.why;
    EXPECT_TRUE(st.checked);
    EXPECT_GE(st.samples, 4 * 3 * 20);  // about one per px along each side, 3 depths
    worst = std::max(worst, st.worst_side_fraction);
  }
  std::printf("clear tags: worst side's dark-sample fraction %.3f (limit %.2f)\n", worst,
              RingCheckOptions{}.max_hidden_side);
  EXPECT_LT(worst, 0.5 * RingCheckOptions{}.max_hidden_side);
}

TEST(RingCheck, ADarkObjectOverPartOfTheRingIsCaughtAndNamed) {
  const auto c = synth::quad({160.3, 200.6}, 36, 0.02, 0.05);  // corners BL, BR, TR, TL
  const cv::Mat img = synth::render_tag(9, c, 320, 400, 1);
  // Something dark (a finger, the target's own wing) covering the outer half of the ring to the
  // right of the tag, over a third of its length; the black square itself untouched.
  const double ring_px = 36.0 / 8;
  const int x0 = int(std::ceil(std::max(c[1].x, c[2].x) + 0.5 * ring_px));
  cv::Mat hidden = img.clone();
  cv::rectangle(hidden, cv::Rect(x0, int(c[2].y) + 4, 40, 12), cv::Scalar(40), cv::FILLED);
  RingCheckStats st;
  EXPECT_TRUE(white_ring_clear(linearize(img, 1), {}, 8, to_f(c), &st)) << st.why;
  EXPECT_FALSE(white_ring_clear(linearize(hidden, 1), {}, 8, to_f(c), &st));
  EXPECT_NE(st.why.find("corners 1-2"), std::string::npos) << st.why;
  EXPECT_GT(st.worst_side_fraction, 0.1);
  // Beyond the ring (farther than one cell out) it is none of the tag's business.
  cv::Mat beyond = img.clone();
  cv::rectangle(beyond, cv::Rect(x0 + int(ring_px) + 2, 0, 80, 400), cv::Scalar(40), cv::FILLED);
  EXPECT_TRUE(white_ring_clear(linearize(beyond, 1), {}, 8, to_f(c), &st)) << st.why;
}

TEST(RingCheck, TagsTooSmallOrOutsideTheImageAreNotJudged) {
  RingCheckStats st;
  const auto small = synth::quad({100.2, 100.7}, 12, 0.1, 0);
  EXPECT_TRUE(white_ring_clear(linearize(synth::render_tag(9, small, 320, 400, 1), 1), {}, 8,
                               to_f(small), &st));
  EXPECT_FALSE(st.checked);
  const auto edge = synth::quad({2.5, 100.7}, 36, 0.1, 0);  // half outside the image
  EXPECT_TRUE(white_ring_clear(linearize(synth::render_tag(9, edge, 320, 400, 1), 1), {}, 8,
                               to_f(edge), &st));
  EXPECT_FALSE(st.checked);
}

TEST(RingCheck, OptionsCheck) {
  std::string why;
  EXPECT_TRUE(RingCheckOptions{}.check(&why)) << why;
  RingCheckOptions o;
  o.depth_far = 0.2;  // below depth_near
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("depth_far"), std::string::npos);
  o = {};
  o.max_darkening = 0;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("max_darkening"), std::string::npos);
}

}  // namespace
}  // namespace mother::calib
