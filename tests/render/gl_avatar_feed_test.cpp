// Tests of render::AvatarFeed: latest wins, nothing is lost silently, the producer never waits.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "render/avatar_feed.hpp"

namespace mother::render {
namespace {

AvatarUpdate update(uint64_t seq) {
  AvatarUpdate u;
  u.sequence = seq;
  u.timestamp_us = int64_t(seq) * 40000;
  u.params[0] = double(seq);
  u.fps = 25;
  return u;
}

TEST(AvatarFeed, EmptyTakeLeavesOutputUntouched) {
  AvatarFeed feed;
  AvatarUpdate out = update(7);
  EXPECT_FALSE(feed.take(&out));
  EXPECT_EQ(out.sequence, 7u);
  EXPECT_FALSE(feed.pending());
  EXPECT_EQ(feed.pushed(), 0u);
}

TEST(AvatarFeed, LatestWinsAndOverwritesAreCounted) {
  AvatarFeed feed;
  for (uint64_t s = 1; s <= 3; ++s) {
    AvatarUpdate u = update(s);
    feed.push(&u);
  }
  EXPECT_TRUE(feed.pending());
  AvatarUpdate out;
  ASSERT_TRUE(feed.take(&out));
  EXPECT_EQ(out.sequence, 3u);
  EXPECT_EQ(out.params[0], 3.0);
  EXPECT_EQ(out.timestamp_us, 120000);
  EXPECT_FALSE(feed.take(&out));  // taken once only
  EXPECT_EQ(out.sequence, 3u);
  EXPECT_EQ(feed.pushed(), 3u);
  EXPECT_EQ(feed.taken(), 1u);
  EXPECT_EQ(feed.overwritten(), 2u);
}

TEST(AvatarFeed, CarriesCameraFrameAndOverlay) {
  AvatarFeed feed;
  AvatarUpdate u = update(5);
  u.camera_bgr = cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
  u.overlay_px = {{1, 2}, {3, 4}};
  u.overlay_edges = {{0, 1}};
  u.pose_valid = true;
  u.camera_from_head.translation() = Eigen::Vector3d(1, 2, 300);
  feed.push_copy(u);
  AvatarUpdate out;
  ASSERT_TRUE(feed.take(&out));
  ASSERT_EQ(out.camera_bgr.size(), cv::Size(64, 48));
  EXPECT_EQ(out.camera_bgr.at<cv::Vec3b>(3, 3), cv::Vec3b(10, 20, 30));
  ASSERT_EQ(out.overlay_px.size(), 2u);
  EXPECT_EQ(out.overlay_px[1].y(), 4.f);
  ASSERT_EQ(out.overlay_edges.size(), 1u);
  EXPECT_TRUE(out.pose_valid);
  EXPECT_DOUBLE_EQ(out.camera_from_head.translation().z(), 300);
  // push_copy kept the producer's update intact.
  EXPECT_EQ(u.overlay_px.size(), 2u);
}

TEST(AvatarFeed, CloseIsSeenAndPendingUpdateSurvives) {
  AvatarFeed feed;
  AvatarUpdate u = update(9);
  feed.push(&u);
  feed.close();
  feed.close();
  EXPECT_TRUE(feed.closed());
  EXPECT_TRUE(feed.pending());
  AvatarUpdate out;
  ASSERT_TRUE(feed.take(&out));
  EXPECT_EQ(out.sequence, 9u);
}

// A fast producer and a slow consumer: the consumer sees increasing sequences ending with the
// last one, and pushed = taken + overwritten (+1 if one is still pending).
TEST(AvatarFeed, ConcurrentProducerNeverLosesTheNewest) {
  AvatarFeed feed;
  constexpr uint64_t kN = 20000;
  std::thread producer([&] {
    AvatarUpdate u;
    for (uint64_t s = 1; s <= kN; ++s) {
      u.sequence = s;
      u.params[0] = double(s);
      feed.push(&u);
    }
    feed.close();
  });
  uint64_t last = 0, seen = 0;
  bool monotonic = true, consistent = true;
  AvatarUpdate out;
  for (;;) {
    const bool closed = feed.closed();  // read before take: a push after this is taken next
    if (feed.take(&out)) {
      monotonic &= out.sequence > last;
      consistent &= out.params[0] == double(out.sequence);
      last = out.sequence;
      ++seen;
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    } else if (closed) {
      break;
    }
  }
  producer.join();
  EXPECT_TRUE(monotonic);
  EXPECT_TRUE(consistent);
  EXPECT_EQ(last, kN);
  EXPECT_EQ(feed.taken(), seen);
  EXPECT_EQ(feed.pushed(), kN);
  EXPECT_EQ(feed.taken() + feed.overwritten(), kN);
}

}  // namespace
}  // namespace mother::render
