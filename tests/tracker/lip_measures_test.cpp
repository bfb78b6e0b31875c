// The track's lip measures (model/lip_measures.hpp) on the fixture model: near 0 for closed
// lips, growing with the jaw, the width narrowing with protrusion; the model's figures follow
// the true lips of apa-ipi-upu; the tracker publishes them for every frame, and over the tracked
// apa-ipi-upu the aperture follows the jaw (the figures printed are the report's).
#include "model/lip_measures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/frame_tracker.hpp"

namespace {

using namespace mother;
using namespace mother::model;
using mother::tracker::FrameTracker;
using mother::tracker::TrackResult;
using mother::tracker::TrackOptions;
using mother::tracker::TrackStatus;
using tracker_test::inputs;

constexpr int kL01 = model::kFirstLip, kL02 = model::kFirstLip + 1;
constexpr int kL17 = model::kFirstLip + 16, kL22 = model::kFirstLip + 21;

const model::Params* posture(const std::string& name) {
  for (const model::PostureRecord& p : inputs().model.postures)
    if (p.name == name) return &p.params;
  return nullptr;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = double(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i)
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma),
        sbb += (b[i] - mb) * (b[i] - mb);
  return sab / std::sqrt(saa * sbb);
}

// The same numbers as the model's full point set gives (the unit evaluates four points only).
TEST(LipMeasures, AreTheModelPointsGapAndCornerDistance) {
  const model::FaceModel& m = inputs().model;
  model::Params p;
  p << 1.2, -0.7, 0.4, 0.9, -0.3, 0.5;
  const model::PointSet s = m.points(p);
  const LipMeasures lm = lip_measures(m, p);
  EXPECT_NEAR(lm.aperture_mm, s.x[kL17].z() - s.x[kL22].z(), 1e-9);
  EXPECT_NEAR(lm.width_mm, (s.x[kL02] - s.x[kL01]).norm(), 1e-9);
  // The corners are on either side of the mid-sagittal plane (the lips are whole in the model,
  // unlike its beads): the width is corner to corner.
  EXPECT_LT(s.x[kL01].y(), -15);
  EXPECT_GT(s.x[kL02].y(), 15);
  EXPECT_NEAR(std::abs(s.x[kL17].y()), 0, 0.5);
}

TEST(LipMeasures, ClosedLipsGiveAboutZero) {
  const model::FaceModel& m = inputs().model;
  for (const char* name : {"apa", "ipi", "upu"}) {
    const model::Params* p = posture(name);
    ASSERT_NE(p, nullptr) << name;
    const LipMeasures lm = lip_measures(m, *p);
    std::printf("[%s] aperture %.3f mm, width %.2f mm\n", name, lm.aperture_mm, lm.width_mm);
    EXPECT_GE(lm.aperture_mm, 0) << name;
    EXPECT_LT(lm.aperture_mm, 0.6) << name;
  }
  const model::Params* a = posture("a");
  ASSERT_NE(a, nullptr);
  EXPECT_GT(lip_measures(m, *a).aperture_mm, 12);  // [a]: wide open
  // Lips pressed past each other in the linear model: 0, never negative.
  model::Params pressed = *posture("apa");
  pressed[model::kLipClosing] += 2;
  EXPECT_EQ(lip_measures(m, pressed).aperture_mm, 0.0);
}

TEST(LipMeasures, ApertureGrowsMonotonicallyWithTheJaw) {
  const model::FaceModel& m = inputs().model;
  for (const char* base : {"", "i", "u", "apa"}) {
    model::Params p = *base ? *posture(base) : model::Params::Zero();
    double last = -1, at0 = 0, at3 = 0;
    for (double j = -3; j <= 3.0001; j += 0.25) {
      p[model::kJawOpening] = j;
      const double a = lip_measures(m, p).aperture_mm;
      EXPECT_GE(a, last) << base << " jaw " << j;
      if (last > 0) {
        EXPECT_GT(a, last + 0.1) << base << " jaw " << j;  // strictly, once open
      }
      last = a;
      if (std::abs(j) < 1e-9) at0 = a;
      if (std::abs(j - 3) < 1e-9) at3 = a;
    }
    std::printf("base [%s]: aperture %.2f mm at jaw 0, %.2f mm at jaw +3\n", base, at0, at3);
    EXPECT_GT(at3, at0 + 8) << base;  // ~4.6 mm per SD on the fixture model
  }
}

TEST(LipMeasures, WidthNarrowsWithProtrusionAndSpreadsWithout) {
  const model::FaceModel& m = inputs().model;
  model::Params p = model::Params::Zero();
  double last = 1e9;
  for (double q = -3; q <= 3.0001; q += 0.5) {
    p[model::kLipProtrusion] = q;
    const double w = lip_measures(m, p).width_mm;
    EXPECT_LT(w, last) << "protrusion " << q;  // more protrusion (rounding): narrower
    last = w;
  }
  p[model::kLipProtrusion] = -2;
  const double spread = lip_measures(m, p).width_mm;
  p[model::kLipProtrusion] = 2;
  const double rounded = lip_measures(m, p).width_mm;
  std::printf("width: protrusion -2 %.2f mm, +2 %.2f mm\n", spread, rounded);
  EXPECT_GT(spread - rounded, 15);
  EXPECT_GT(lip_measures(m, *posture("i")).width_mm, lip_measures(m, *posture("u")).width_mm + 8);
  // The pose plays no part: the function only sees the parameters (and the head frame's
  // lips); a result's measures are its parameters' whatever its camera_from_head.
}

// The model's measures at the parameters fitted to the true points follow the true lips.
TEST(LipMeasures, FollowTheTrueLipsOfApaIpiUpu) {
  const auto& in = inputs();
  double se_a = 0, se_w = 0;
  int n = 0;
  for (const model::TruthFrame& f : in.apa_truth.frames) {
    if (!f.points.valid[kL17] || !f.points.valid[kL22] || !f.points.valid[kL01] ||
        !f.points.valid[kL02])
      continue;
    const LipMeasures lm = lip_measures(in.model, in.model.fit(f.points));
    const double a = std::max(0.0, f.points.x[kL17].z() - f.points.x[kL22].z());
    const double w = (f.points.x[kL02] - f.points.x[kL01]).norm();
    se_a += (lm.aperture_mm - a) * (lm.aperture_mm - a),
        se_w += (lm.width_mm - w) * (lm.width_mm - w);
    ++n;
  }
  ASSERT_GT(n, 150);
  const double rms_a = std::sqrt(se_a / n), rms_w = std::sqrt(se_w / n);
  std::printf(
      "model at the fitted truth vs the true lips, %d frames: aperture RMS %.2f mm, width "
      "RMS %.2f mm\n",
      n, rms_a, rms_w);
  EXPECT_LT(rms_a, 1.0);
  EXPECT_LT(rms_w, 1.5);
}

// FrameTracker fills both for every frame; over the tracked apa-ipi-upu the aperture follows
// the jaw and the true lips.
TEST(LipMeasures, TrackedApaIpiUpu) {
  const auto& in = inputs();
  const std::vector<cv::Mat>& frames = tracker_test::fixture_frames("apa-ipi-upu.mkv");
  ASSERT_EQ(frames.size(), 169u);
  FrameTracker ft(in.model, in.mesh, in.textures, in.rig, TrackOptions());
  std::vector<double> aperture, width, jaw, truth_aperture;
  double se = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    TrackResult r;
    ft.track(frames[i], &r);
    const LipMeasures lm = lip_measures(in.model, r.params);
    ASSERT_EQ(r.lip_aperture_mm, lm.aperture_mm) << i;
    ASSERT_EQ(r.lip_width_mm, lm.width_mm) << i;
    EXPECT_NE(r.status, TrackStatus::kLost) << i;
    aperture.push_back(r.lip_aperture_mm), width.push_back(r.lip_width_mm);
    jaw.push_back(r.params[model::kJawOpening]);
    const model::TruthFrame& t = tracker_test::truth_frame(int(i));
    truth_aperture.push_back(std::max(0.0, t.points.x[kL17].z() - t.points.x[kL22].z()));
    se += (aperture.back() - truth_aperture.back()) * (aperture.back() - truth_aperture.back());
  }
  const double r_jaw = pearson(aperture, jaw), r_truth = pearson(aperture, truth_aperture);
  const auto [amin, amax] = std::minmax_element(aperture.begin(), aperture.end());
  const auto [wmin, wmax] = std::minmax_element(width.begin(), width.end());
  const auto [tmin, tmax] = std::minmax_element(truth_aperture.begin(), truth_aperture.end());
  std::printf(
      "tracked apa-ipi-upu, %zu frames: corr(lip_aperture_mm, jaw_opening) %.3f, "
      "corr(lip_aperture_mm, true gap) %.3f, RMS vs true gap %.2f mm; lip_aperture_mm "
      "%.2f..%.2f (true %.2f..%.2f), lip_width_mm %.2f..%.2f\n",
      frames.size(), r_jaw, r_truth, std::sqrt(se / double(frames.size())), *amin, *amax, *tmin,
      *tmax, *wmin, *wmax);
  EXPECT_GT(r_jaw, 0.9);                                  // 0.96 when written
  EXPECT_GT(r_truth, 0.97);                               // 0.99
  EXPECT_LT(std::sqrt(se / double(frames.size())), 1.5);  // 0.93 mm
  // Closed for the three [p]s: the minimum is a closure.
  EXPECT_LT(*amin, 1.0);
  EXPECT_GT(*amax, 10.0);
}

}  // namespace
