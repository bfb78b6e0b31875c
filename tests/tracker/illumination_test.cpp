// The illumination model (TrackOptions::illumination, tracker/fitter.hpp): a gain gradient
// across a view is fitted, and the seed's closed-form gain stays in the plausible range where
// the least-squares gain collapses on a misaligned synthesis.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/evaluation.hpp"
#include "tracker/fitter.hpp"

namespace {

using namespace mother;
using namespace mother::tracker;
using tracker_test::inputs;
using tracker_test::truth_frame;

// The frame with the direct view's brightness ramped along x: × (1 + slope · (x − x0) / 100 px).
cv::Mat ramped(const cv::Mat& bgr, const capture::PixelRect& r, double x0, double slope) {
  cv::Mat out = bgr.clone();
  for (int y = r.y; y < r.y + r.h; ++y)
    for (int x = r.x; x < r.x + r.w; ++x) {
      const double k = std::max(0.0, 1 + slope * (x - x0) / 100);
      cv::Vec3b& p = out.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(p[c] * k);
    }
  return out;
}

TEST(Illumination, GainGradientAcrossAViewIsFitted) {
  const auto& in = inputs();
  const int idx = 120;  // at rest
  const model::TruthFrame& t = truth_frame(idx);
  const FitState truth = oracle_state(in.model, t);
  // The ramp's origin: the face's centre in the direct view (the model's mean beads there).
  const model::PointSet pts = in.model.points(truth.params);
  double x0 = 0;
  int n = 0;
  for (int i = 0; i < model::kBeads; ++i)
    if (pts.valid[i]) {
      const Eigen::Vector3d x = truth.camera_from_head * pts.x[i];
      x0 += in.rig.K(0, 0) * x.x() / x.z() + in.rig.K(0, 2), ++n;
    }
  x0 /= n;
  const double slope = 0.2;
  const cv::Mat frame =
      ramped(tracker_test::fixture_frames("apa-ipi-upu.mkv")[idx], in.rig.split.direct, x0, slope);
  double rms[2], rot[2];
  FitState fitted[2];
  const Illumination models[2] = {Illumination::kGainOffset, Illumination::kImageGradient};
  for (int k = 0; k < 2; ++k) {
    TrackOptions opt;
    opt.illumination = models[k];
    FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
    fit.set_frame(frame);
    FitState s = truth;
    FitStats st;
    for (int pass = 0; pass < 3; ++pass) st = fit.fit_gn(&s);
    rms[k] = st.rms;
    rot[k] = truth_errors(in.model, s.params, s.camera_from_head, t).rot_err_deg;
    fitted[k] = s;
    std::printf("%s: rms %.2f, rotation error %.3f deg, direct gain %.3f shade %.3f %.3f\n",
                k ? "gain gradient" : "gain + offset", rms[k], rot[k], s.gain[0], s.shade[0][0],
                s.shade[0][1]);
  }
  // The ramp is found (its slope times the gain, about 1) in the direct view only.
  EXPECT_NEAR(fitted[1].shade[0][0], slope * fitted[1].gain[0], 0.06);
  EXPECT_LT(std::abs(fitted[1].shade[0][1]), 0.05);
  EXPECT_LT(std::abs(fitted[1].shade[1][0]), 0.05);
  EXPECT_EQ(fitted[0].shade[0][0], 0.0);  // gain + offset: no shading term
  EXPECT_LT(rms[1], 0.9 * rms[0]);
  EXPECT_LE(rot[1], rot[0] + 0.02);
  EXPECT_LT(rot[1], 0.5);
}

// A synthesis 8 mm beside the face: the least-squares gain regresses toward 0 (the prediction
// barely correlates with the frame); the seed's cost holds it within 0.6–1.8, so the descent
// does not lower the RMS by flattening the prediction, and comes back toward the face.
TEST(Illumination, SeedGainStaysPlausibleOnAMisalignedSynthesis) {
  const auto& in = inputs();
  const int idx = 30;
  const model::TruthFrame& t = truth_frame(idx);
  TrackOptions opt;
  opt.method = Method::kSeed;
  FrameFitter fit(in.model, in.mesh, in.textures, in.rig, opt);
  fit.set_frame(tracker_test::fixture_frames("apa-ipi-upu.mkv")[idx]);
  FitState s = oracle_state(in.model, t);
  s.camera_from_head.translation() += s.camera_from_head.linear() * Eigen::Vector3d(0, 8, -3);
  FitState free_gain = s;
  fit.evaluate(&free_gain, true);
  const double before = truth_errors(in.model, s.params, s.camera_from_head, t).trans_err_mm;
  const FitStats st = fit.fit_seed(&s);
  const double after = truth_errors(in.model, s.params, s.camera_from_head, t).trans_err_mm;
  std::printf(
      "least-squares gain there %.3f / %.3f; seed: gain %.3f / %.3f, rms %.2f, "
      "translation error %.2f -> %.2f mm\n",
      free_gain.gain[0], free_gain.gain[1], s.gain[0], s.gain[1], st.rms, before, after);
  EXPECT_LT(std::min(free_gain.gain[0], free_gain.gain[1]), 0.6);
  for (int v = 0; v < 2; ++v) {
    EXPECT_GE(s.gain[v], 0.6 - 1e-9);
    EXPECT_LE(s.gain[v], 1.8 + 1e-9);
  }
  EXPECT_LT(after, 0.5 * before);
}

}  // namespace
