// The fake V4L2 device's buffer timestamps, as a driver's: paced, each buffer is stamped with its
// delivery time on CLOCK_MONOTONIC (so `mother track --realtime` can measure glass-to-parameters
// latency through it), and the stamps keep the recording's spacing exactly; unpaced (frames made
// on demand, no arrival), the recorded timestamps, as before.
#include <gtest/gtest.h>
#include <time.h>

#include <vector>

#include "capture/fake_v4l2.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

TEST(FakeV4l2Stamps, PacedBuffersCarryTheDeliveryTimeOnTheMonotonicClock) {
  auto frames = testing::mjpeg_frames(5);
  for (size_t i = 0; i < frames.size(); ++i)
    frames[i].timestamp_us = testing::kFirstTs + int64_t(i) * 10'000;  // 100 fps
  SourceOptions opt;
  opt.paced = true;
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake_source_from_frames(frames, "stamps", opt, &src).ok());
  const int64_t before = monotonic_us();
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  std::vector<int64_t> dequeued;
  for (;;) {
    Frame f;
    const Status s = src->next(&f, 1000);
    if (s.is_end()) break;
    ASSERT_TRUE(s.ok()) << s.message;
    dequeued.push_back(monotonic_us());
    got.push_back(f);
  }
  ASSERT_EQ(got.size(), 5u);
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_GE(got[i].timestamp_us, before) << i;       // stamped after STREAMON …
    EXPECT_LE(got[i].timestamp_us, dequeued[i]) << i;  // … and before it was dequeued
    EXPECT_EQ(got[i].timestamp_us - got[0].timestamp_us,
              frames[i].timestamp_us - frames[0].timestamp_us)
        << i;  // the recording's spacing, to the µs
  }
}

TEST(FakeV4l2Stamps, UnpacedBuffersKeepTheRecordedTimestamps) {
  const auto frames = testing::mjpeg_frames(4);
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake_source_from_frames(frames, "recorded", {}, &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  EXPECT_TRUE(testing::drain(src.get(), &got).is_end());
  ASSERT_EQ(got.size(), 4u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].timestamp_us, frames[i].timestamp_us);
}

}  // namespace
}  // namespace mother::capture
