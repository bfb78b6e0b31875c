// The tracked trajectories of [apa] [ipi] [upu] behave as the paper describes (§4.2, Fig. 7):
// the jaw opens for [a], lips and jaw close in synergy for [p], the lips are rounded through
// [upu]; no frame is lost and the error stays near the oracle's.
#include <gtest/gtest.h>

#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/frame_tracker.hpp"

namespace {

using namespace mother;
using namespace mother::tracker;
using tracker_test::inputs;

TEST(Trajectory, ApaIpiUpuFollowsThePhonetics) {
  const auto& in = inputs();
  const std::vector<cv::Mat>& frames = tracker_test::fixture_frames("apa-ipi-upu.mkv");
  ASSERT_EQ(frames.size(), 169u);
  FrameTracker ft(in.model, in.mesh, in.textures, in.rig, TrackOptions());
  std::vector<TrackResult> r(frames.size());
  int lost = 0;
  double rms = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    ft.track(frames[i], &r[i]);
    lost += r[i].status == TrackStatus::kLost;
    rms += r[i].rms;
  }
  rms /= double(frames.size());
  EXPECT_EQ(lost, 0);
  EXPECT_LT(rms, 16.0);
  auto mean = [&](int k, int a, int b) {
    double s = 0;
    for (int i = a; i <= b; ++i) s += r[size_t(i)].params[k];
    return s / (b - a + 1);
  };
  // Segments by name from the labels; words: apa 20–34, ipi 72–85, upu 124–137.
  double jaw_a = 0, jaw_p = 0, close_p = 0, close_a = 0;
  int na = 0, np = 0;
  for (const PhonemeSegment& s : in.apa_segments) {
    if (s.name == "a") {
      jaw_a += mean(model::kJawOpening, s.first_frame, s.last_frame);
      close_a += mean(model::kLipClosing, s.first_frame, s.last_frame);
      ++na;
    }
    if (s.name == "p") {
      jaw_p += mean(model::kJawOpening, s.first_frame, s.last_frame);
      close_p += mean(model::kLipClosing, s.first_frame, s.last_frame);
      ++np;
    }
  }
  ASSERT_EQ(na, 2);
  ASSERT_EQ(np, 3);
  jaw_a /= na, close_a /= na, jaw_p /= np, close_p /= np;
  const double jaw_rest = mean(model::kJawOpening, 0, 19);
  std::printf("jaw: [a] %.2f [p] %.2f rest %.2f; closing: [p] %.2f [a] %.2f; rms %.2f\n", jaw_a,
              jaw_p, jaw_rest, close_p, close_a, rms);
  EXPECT_GT(jaw_a, jaw_rest + 2.0);  // the jaw opens for [a]
  EXPECT_LT(jaw_p, jaw_a - 1.0);     // ... and closes with the lips for [p]
  EXPECT_GT(close_p, close_a + 0.5);
  const double pro_upu = mean(model::kLipProtrusion, 124, 137);
  const double pro_ipi = mean(model::kLipProtrusion, 72, 85);
  std::printf("protrusion: [upu] %.2f [ipi] %.2f\n", pro_upu, pro_ipi);
  EXPECT_GT(pro_upu, pro_ipi + 1.0);  // rounded through [upu], spread for [ipi]
  for (int i = 124; i <= 137; ++i) EXPECT_GT(r[size_t(i)].params[model::kLipProtrusion], pro_ipi);
}

}  // namespace
