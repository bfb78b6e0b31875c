// The "allocation-free per frame": once warm (batches sized at construction, the
// synthesis' buffers grown on the first frames), a Gauss–Newton frame — the grey pyramid and its
// gradients, the fit and any resynthesis inside it — allocates nothing on the heap; and the
// pyramid's kernels compute what OpenCV's pyrDown and Sobel do.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "tests/common/alloc_counter.hpp"
#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/evaluation.hpp"
#include "tracker/fitter.hpp"
#include "tracker/image_pyramid.hpp"

namespace {

using namespace mother;
using namespace mother::tracker;

TEST(Alloc, WarmGaussNewtonFramesAllocateNothing) {
  const auto& in = tracker_test::inputs();
  const auto& frames = tracker_test::fixture_frames("apa-ipi-upu.mkv");
  FrameFitter fit(in.model, in.mesh, in.textures, in.rig, TrackOptions{});
  FitState s = oracle_state(in.model, tracker_test::truth_frame(0));
  fit.set_frame(frames[0]);
  fit.evaluate(&s, true);
  // Warm-up over the [apa] opening (the most samples in view), then count over 60 frames that
  // include resyntheses.
  for (int k = 1; k <= 30; ++k) fit.set_frame(frames[size_t(k)]), fit.fit_gn(&s);
  long in_fit = 0, in_set_frame = 0;
  int syntheses = 0;
  for (int k = 31; k <= 90; ++k) {
    in_set_frame += test_alloc::allocations_in([&] { fit.set_frame(frames[size_t(k)]); });
    FitStats st;
    in_fit += test_alloc::allocations_in([&] { st = fit.fit_gn(&s); });
    syntheses += st.syntheses;
  }
  std::printf("60 warm frames: %ld allocations in fit_gn (%d syntheses), %ld in set_frame\n",
              in_fit, syntheses, in_set_frame);
  EXPECT_GT(syntheses, 0);           // the count covers resyntheses too
  std::vector<int>* keep = nullptr;  // and the counter does count
  EXPECT_GT(test_alloc::allocations_in([&] { keep = new std::vector<int>(8); }), 0);
  delete keep;
  EXPECT_EQ(in_fit, 0);
  EXPECT_EQ(in_set_frame, 0);
}

// Largest absolute difference between two CV_32F images of one size.
double max_diff(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  if (a.size() != b.size()) return 1e9;
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(ImagePyramid, MatchesOpenCvOnAFixtureFrameAndOddSizes) {
  const cv::Mat& bgr = tracker_test::fixture_frames("apa-ipi-upu.mkv")[40];
  for (const cv::Rect roi : {cv::Rect(0, 0, bgr.cols, bgr.rows), cv::Rect(3, 5, 77, 41)}) {
    const cv::Mat in = bgr(roi).clone();
    cv::Mat g8, ref;
    cv::cvtColor(in, g8, cv::COLOR_BGR2GRAY);
    g8.convertTo(ref, CV_32F);
    cv::Mat gx, gy, rgx, rgy, half, rhalf;
    sobel_3x3(ref, &gx, &gy);
    cv::Sobel(ref, rgx, CV_32F, 1, 0, 3, 1.0 / 8.0);
    cv::Sobel(ref, rgy, CV_32F, 0, 1, 3, 1.0 / 8.0);
    EXPECT_LT(max_diff(gx, rgx), 1e-3) << roi;
    EXPECT_LT(max_diff(gy, rgy), 1e-3) << roi;
    pyr_down(ref, &half);
    cv::pyrDown(ref, rhalf);
    EXPECT_LT(max_diff(half, rhalf), 1e-3) << roi;
  }
}

}  // namespace
