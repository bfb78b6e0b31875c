// The tracker thread on the fake V4L2 device: every frame fitted in replay, a dozen black frames
// injected → the track is declared lost and recovers by itself within 10 frames (with or without
// the face detector); the live path
// takes frames from the latest-wins slot without making the capture thread wait.
#include <gtest/gtest.h>

#include <vector>

#include "capture/capture_thread.hpp"
#include "capture/source.hpp"
#include "tests/tracker/tracker_fixture_util.hpp"
#include "tracker/tracker_thread.hpp"

namespace {

using namespace mother;
using namespace mother::tracker;
using tracker_test::fixture;
using tracker_test::inputs;

// A dozen black frames from frame 8 (injected by the fake V4L2 device): declared lost, then
// back within 10 frames of the first good one, with and without the Haar face detection
// (`mother track`'s default re-initialises from it).
void recovers_after_black_frames(bool face_detector, bool known_start) {
  const auto& in = inputs();
  TrackOptions opt;
  opt.use_face_detector = face_detector;  // off: the last good pose re-initialises
  FrameTracker ft(in.model, in.mesh, in.textures, in.rig, opt);
  if (known_start)
    ft.set_initial_pose([&] {
      Eigen::Isometry3d p;
      p.matrix() = in.apa_truth.frames[0].camera_from_head;
      return p;
    }());
  std::unique_ptr<capture::FrameSource> src;
  ASSERT_TRUE(
      capture::open_source("fake:" + fixture("apa-ipi-upu.mkv") + "?faults=black@8x12", {}, &src)
          .ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<TrackResult> results;
  TrackerThread trk(&ft);
  trk.set_consumer([&](const TrackResult& r, const cv::Mat&) { results.push_back(r); });
  trk.start_replay(src.get(), 34);
  trk.join();
  src->stop();
  ASSERT_EQ(results.size(), 34u);
  EXPECT_EQ(trk.stats().dropped, 0u);
  for (int i = 0; i < 8; ++i) EXPECT_NE(results[i].status, TrackStatus::kLost) << i;
  int lost = 0;
  for (int i = 8; i < 20; ++i) lost += results[i].status == TrackStatus::kLost;
  EXPECT_GE(lost, 8);  // declared lost after `lost_after` bad frames
  int back = -1;
  for (int i = 20; i < 34; ++i)
    if (results[i].status != TrackStatus::kLost) {
      back = i;
      break;
    }
  ASSERT_GE(back, 20);
  EXPECT_LE(back - 20, 10);
  EXPECT_EQ(results[back].status, TrackStatus::kRecovered);
  for (int i = back; i < 34; ++i) EXPECT_LT(results[i].rms, opt.lost_rms) << i;
  for (size_t i = 0; i < results.size(); ++i) EXPECT_EQ(results[i].frame, i);
}

TEST(TrackerThread, RecoversAfterADozenBlackFrames) { recovers_after_black_frames(false, true); }

// request_reset (the capture thread's reopen hook calls it): the next frame is re-initialised —
// published as recovered, not tracked from the previous estimate — and counted; the track goes
// on as good as before.
TEST(TrackerThread, ResetRequestReinitialisesTheNextFrame) {
  const auto& in = inputs();
  TrackOptions opt;
  opt.use_face_detector = false;
  FrameTracker ft(in.model, in.mesh, in.textures, in.rig, opt);
  ft.set_initial_pose([&] {
    Eigen::Isometry3d p;
    p.matrix() = in.apa_truth.frames[0].camera_from_head;
    return p;
  }());
  std::unique_ptr<capture::FrameSource> src;
  ASSERT_TRUE(capture::open_source("fake:" + fixture("apa-ipi-upu.mkv"), {}, &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<TrackResult> results;
  TrackerThread trk(&ft);
  trk.set_consumer([&](const TrackResult& r, const cv::Mat&) {
    results.push_back(r);
    if (results.size() == 15) trk.request_reset();  // from the tracker thread, as any thread may
  });
  trk.start_replay(src.get(), 24);
  trk.join();
  src->stop();
  ASSERT_EQ(results.size(), 24u);
  EXPECT_EQ(trk.stats().resets, 1u);
  EXPECT_EQ(trk.stats().dropped, 0u);
  for (size_t i = 1; i < results.size(); ++i) {
    EXPECT_EQ(results[i].status, i == 15 ? TrackStatus::kRecovered : TrackStatus::kTracking) << i;
    EXPECT_LT(results[i].rms, opt.lost_rms) << i;
  }
}

// As `mother track` runs: the face detector on, no initial pose given (the neutral texture's).
TEST(TrackerThread, RecoversAfterADozenBlackFramesWithTheFaceDetector) {
  recovers_after_black_frames(true, false);
}

TEST(TrackerThread, LiveTakesTheNewestFrameAndCountsDrops) {
  const auto& in = inputs();
  TrackOptions opt;
  opt.use_face_detector = false;
  FrameTracker ft(in.model, in.mesh, in.textures, in.rig, opt);
  capture::SourceOptions so;
  so.paced = true;  // like a camera: 25 fps whatever the tracker does
  std::unique_ptr<capture::FrameSource> src;
  ASSERT_TRUE(capture::open_source("file:" + fixture("apa-ipi-upu.mkv"), so, &src).ok());
  capture::LatestSlot<capture::Frame> slot;
  capture::CaptureThread cap(std::move(src), &slot);
  TrackerThread trk(&ft);
  uint64_t last_seq = 0;
  bool increasing = true;
  int n = 0;
  trk.set_consumer([&](const TrackResult& r, const cv::Mat&) {
    if (n++ && r.sequence <= last_seq) increasing = false;
    last_seq = r.sequence;
  });
  ASSERT_TRUE(cap.start().ok());
  trk.start_live(&slot, -1, 12);
  trk.join();
  cap.stop();
  EXPECT_EQ(trk.stats().fitted, 12u);
  EXPECT_TRUE(increasing);
  EXPECT_TRUE(trk.status().ok()) << trk.status().message;
  // Drops = sequence gaps between fitted frames = what the slot overwrote meanwhile.
  EXPECT_EQ(trk.stats().dropped, last_seq + 1 - 12);
}

}  // namespace
