// FrameTracker's anchor re-learning off the tracker thread: the Haar detection every 251 good
// frames runs on the worker and is applied 30 frames later (or before a re-initialisation), and
// the first good frame reuses its re-initialisation's detection. Tracking results — every
// frame's parameters, pose and RMS, the anchor, and a re-initialisation that uses the anchor —
// are bit-identical to the detections run inline in the fit (set_anchor_worker(false)), with the
// re-initialisation after the worker's result was applied and while it is still pending.
// (~300 frames × 4 runs: a few seconds.)
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/frame_tracker.hpp"

namespace {

using namespace mother;
using namespace mother::tracker;

struct Run {
  std::vector<TrackResult> results;
  bool anchor_known = false;
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  double width_times_depth = 0;
  double first_width_times_depth = 0;  // learned on frame 0
  FrameTracker::AnchorCounts counts;
};

// The fixture's 203 frames forwards, then backwards (no jump at the turn), `frames` of them; the
// track is forgotten (reset) before frame `reset_at`: re-initialised from the detector and anchor.
Run track(bool worker, int frames, int reset_at) {
  const auto& in = tracker_test::inputs();
  const auto& video = tracker_test::fixture_frames("apa-ipi-upu.mkv");
  TrackOptions opt;  // `mother track`'s defaults: the face detector on
  FrameTracker ft(in.model, in.mesh, in.textures, in.rig, opt);
  ft.set_anchor_worker(worker);
  Run run;
  const int n = int(video.size());
  for (int k = 0; k < frames; ++k) {
    const int period = 2 * n - 2;
    const int i = k % period < n ? k % period : period - k % period;
    if (k == reset_at) ft.reset();
    TrackResult r;
    ft.track(video[size_t(i)], &r);
    run.results.push_back(r);
    if (k == 0) run.first_width_times_depth = ft.width_times_depth();
  }
  run.anchor_known = ft.anchor_known();
  run.anchor = ft.anchor_in_head();
  run.width_times_depth = ft.width_times_depth();
  run.counts = ft.anchor_counts();
  return run;
}

void expect_same(const Run& a, const Run& b) {
  ASSERT_EQ(a.results.size(), b.results.size());
  for (size_t k = 0; k < a.results.size(); ++k) {
    const TrackResult &x = a.results[k], &y = b.results[k];
    EXPECT_EQ(x.status, y.status) << "frame " << k;
    EXPECT_EQ(x.rms, y.rms) << "frame " << k;
    EXPECT_TRUE(x.params == y.params) << "frame " << k;
    EXPECT_TRUE(x.camera_from_head.matrix() == y.camera_from_head.matrix()) << "frame " << k;
  }
  EXPECT_EQ(a.anchor_known, b.anchor_known);
  EXPECT_TRUE(a.anchor == b.anchor);
  EXPECT_EQ(a.width_times_depth, b.width_times_depth);
}

void compare(int frames, int reset_at) {
  const Run in_fit = track(false, frames, reset_at);
  const Run worker = track(true, frames, reset_at);
  std::printf("reset at %d: inline %d detections; worker: %d reused, %d on the worker, %d inline\n",
              reset_at, in_fit.counts.inline_runs, worker.counts.reused, worker.counts.worker_runs,
              worker.counts.inline_runs);
  ASSERT_TRUE(worker.anchor_known);  // the detector finds the face: the anchor is learned
  EXPECT_GT(worker.width_times_depth, 0);
  // The re-learning changed the anchor (else the comparison would not see it applied).
  EXPECT_NE(worker.width_times_depth, worker.first_width_times_depth);
  // Inline: frame 0 (after its re-initialisation's own detection) and the re-learning on frame
  // 251 (the recovery frame learns nothing: the anchor is known and recent).
  EXPECT_EQ(in_fit.counts.inline_runs, 2);
  // Worker: frame 0 reuses its re-initialisation's detection (one detection fewer), the
  // re-learning runs on the worker; none inline.
  EXPECT_EQ(worker.counts.reused, 1);
  EXPECT_EQ(worker.counts.worker_runs, 1);
  EXPECT_EQ(worker.counts.inline_runs, 0);
  expect_same(in_fit, worker);
  // The re-initialisation placed the head where the anchor says: the track goes on.
  EXPECT_NE(worker.results[size_t(reset_at)].status, TrackStatus::kLost);
  EXPECT_EQ(worker.results.back().status, TrackStatus::kTracking);
}

// Submitted on frame 251 (the 251st good frame after frame 0's learning), applied before frame
// 281; the re-initialisation at 290 uses the re-learned anchor.
TEST(AnchorWorker, SameResultsAsInlineDetectionAfterPickup) { compare(300, 290); }

// The re-initialisation at 262 comes while the worker's detection is pending: it waits for it.
TEST(AnchorWorker, SameResultsWhenReinitialisedWhilePending) { compare(272, 262); }

}  // namespace
