// The fake V4L2 device played through the real V4L2 source: bit-exact replay, end of stream,
// loops, pacing, info() and resource hygiene.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <chrono>
#include <thread>

#include "capture/fake_v4l2.hpp"
#include "capture/v4l2_source.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

using testing::drain;
using testing::mjpeg_frames;
using testing::yuyv_frames;

void expect_same(const std::vector<Frame>& got, const std::vector<Frame>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(got[i].sequence, want[i].sequence);
    EXPECT_EQ(got[i].timestamp_us, want[i].timestamp_us);
    EXPECT_EQ(got[i].fourcc, want[i].fourcc);
    EXPECT_EQ(got[i].width, want[i].width);
    EXPECT_EQ(got[i].height, want[i].height);
    EXPECT_FALSE(got[i].corrupt);
    EXPECT_TRUE(got[i].payload == want[i].payload);
  }
}

TEST(FakeV4l2Replay, MjpegFramesAreByteIdenticalWithTimestampsAndSequences) {
  auto frames = mjpeg_frames(20);
  std::unique_ptr<FrameSource> src;
  SourceOptions opt;
  ASSERT_TRUE(open_fake_source_from_frames(frames, "mem", opt, &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  Status s = drain(src.get(), &got);
  EXPECT_TRUE(s.is_end()) << s.message;
  expect_same(got, frames);
  SourceStats st = src->stats();
  EXPECT_EQ(st.delivered, 20u);
  EXPECT_EQ(st.driver_dropped, 0u);
  EXPECT_EQ(st.corrupt, 0u);
  EXPECT_EQ(st.retries, 0u);
  // The stream stays ended.
  Frame f;
  EXPECT_TRUE(src->next(&f, 10).is_end());
}

TEST(FakeV4l2Replay, YuyvFramesAreByteIdenticalAndStrideReported) {
  auto frames = yuyv_frames(12);
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake_source_from_frames(frames, "yuyv", SourceOptions{}, &src).ok());
  EXPECT_EQ(src->info().fourcc, kFourccYUYV);
  EXPECT_EQ(src->info().stride, 64 * 2);
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  EXPECT_TRUE(drain(src.get(), &got).is_end());
  expect_same(got, frames);
  for (const auto& f : got) EXPECT_EQ(f.stride, 128);
}

TEST(FakeV4l2Replay, InfoReportsWhatTheDriverChoseAndDeviceTags) {
  std::unique_ptr<FrameSource> src;
  SourceOptions opt;
  ASSERT_TRUE(open_fake_source_from_frames(mjpeg_frames(4), "x.mkv", opt, &src).ok());
  const SourceInfo& in = src->info();
  EXPECT_EQ(in.kind, "fake");
  EXPECT_EQ(in.name, "fake:x.mkv");
  EXPECT_EQ(in.description, "mother fake V4L2");
  EXPECT_EQ(in.fourcc, kFourccMJPG);
  EXPECT_EQ(in.width, 160);
  EXPECT_EQ(in.height, 120);
  EXPECT_EQ(in.stride, 0);
  EXPECT_NEAR(in.fps, 30.0, 0.01);
  EXPECT_EQ(in.buffer_count, 3);
  EXPECT_EQ(in.tags.at("device_card"), "mother fake V4L2");
  EXPECT_EQ(in.tags.at("device_driver"), "mother-fake");
  EXPECT_EQ(in.tags.at("device_bus"), "platform:mother-fake");
  EXPECT_EQ(in.tags.at("timestamps"), "driver CLOCK_MONOTONIC, start of exposure");
  EXPECT_EQ(in.tags.at("control_brightness"), "128");
  EXPECT_EQ(in.tags.at("control_auto_exposure"), "3");
  EXPECT_EQ(in.tags.at("control_exposure_time_absolute"), "156");
}

TEST(FakeV4l2Replay, SourceReleasesFdsMappingsAndBuffers) {
  FakeV4l2Config cfg;
  std::unique_ptr<FakeV4l2Device> dev;
  ASSERT_TRUE(FakeV4l2Device::from_frames(mjpeg_frames(5), cfg, &dev).ok());
  {
    std::unique_ptr<FrameSource> src;
    ASSERT_TRUE(open_v4l2_source(cfg.device_path, SourceOptions{}, &src, dev.get()).ok());
    auto c = dev->counters();
    EXPECT_EQ(c.open_fds, 1);
    EXPECT_EQ(c.buffers, 3);
    EXPECT_EQ(c.mapped, 3);
    ASSERT_TRUE(src->start().ok());
    EXPECT_TRUE(dev->counters().streaming);
    Frame f;
    ASSERT_TRUE(src->next(&f, 100).ok());
    ASSERT_TRUE(src->stop().ok());
    c = dev->counters();
    EXPECT_FALSE(c.streaming);
    EXPECT_EQ(c.mapped, 0);
    EXPECT_EQ(c.buffers, 0);  // REQBUFS 0 after munmap
    // A stopped source can start again and goes on where the stream was.
    ASSERT_TRUE(src->start().ok());
    ASSERT_TRUE(src->next(&f, 100).ok());
    EXPECT_EQ(f.sequence, testing::kFirstSeq + 1);
  }
  auto c = dev->counters();
  EXPECT_EQ(c.open_fds, 0);
  EXPECT_EQ(c.mapped, 0);
  EXPECT_FALSE(c.streaming);
}

TEST(FakeV4l2Replay, LoopKeepsSequencesAndTimestampsIncreasing) {
  std::unique_ptr<FrameSource> src;
  SourceOptions opt;
  opt.loop = true;
  ASSERT_TRUE(open_fake_source_from_frames(mjpeg_frames(3), "loop", opt, &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  for (int i = 0; i < 10; ++i) {
    Frame f;
    ASSERT_TRUE(src->next(&f, 100).ok()) << i;
    got.push_back(f);
  }
  for (size_t i = 1; i < got.size(); ++i) {
    EXPECT_EQ(got[i].sequence, got[i - 1].sequence + 1) << i;
    EXPECT_GT(got[i].timestamp_us, got[i - 1].timestamp_us) << i;
  }
  EXPECT_TRUE(got[3].payload == got[0].payload);
  EXPECT_EQ(src->stats().driver_dropped, 0u);
}

TEST(FakeV4l2Replay, PacedDeliveryFollowsTimestamps) {
  auto frames = mjpeg_frames(6);
  for (size_t i = 0; i < frames.size(); ++i)
    frames[i].timestamp_us = testing::kFirstTs + int64_t(i) * 10'000;  // 100 fps: 50 ms in all
  std::unique_ptr<FrameSource> src;
  SourceOptions opt;
  opt.paced = true;
  ASSERT_TRUE(open_fake_source_from_frames(frames, "paced", opt, &src).ok());
  auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  EXPECT_TRUE(drain(src.get(), &got).is_end());
  double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(got.size(), 6u);
  EXPECT_GE(ms, 45.0);  // frame 5 is due 50 ms after STREAMON
  EXPECT_LT(ms, 1000.0);
  // Nothing is ready before the next frame is due.
  std::unique_ptr<FrameSource> again;
  ASSERT_TRUE(open_fake_source_from_frames(frames, "paced", opt, &again).ok());
  ASSERT_TRUE(again->start().ok());
  Frame f;
  ASSERT_TRUE(again->next(&f, 100).ok());
  EXPECT_TRUE(again->next(&f, 0).is_timeout());
}

TEST(FakeV4l2Replay, PacedDeviceDropsFramesWhenTheApplicationHoldsEveryBuffer) {
  // Raw use of the device: queue one buffer, never give it back, let frames fall due.
  auto frames = mjpeg_frames(5);
  for (size_t i = 0; i < 4; ++i) frames[i].timestamp_us = int64_t(i) * 5'000;
  frames[4].timestamp_us = 80'000;
  FakeV4l2Config cfg;
  cfg.paced = true;
  std::unique_ptr<FakeV4l2Device> dev;
  ASSERT_TRUE(FakeV4l2Device::from_frames(frames, cfg, &dev).ok());
  std::unique_ptr<FrameSource> src;
  SourceOptions opt;
  opt.buffer_count = 2;
  ASSERT_TRUE(open_v4l2_source(cfg.device_path, opt, &src, dev.get()).ok());
  ASSERT_TRUE(src->start().ok());
  Frame f;
  ASSERT_TRUE(src->next(&f, 100).ok());  // frame 0; the source requeues at once
  std::this_thread::sleep_for(std::chrono::milliseconds(40));  // frames 1..3 due: 2 buffers
  std::vector<Frame> got;
  EXPECT_TRUE(drain(src.get(), &got, 200).is_end());
  // Two buffers were queued: frames 1 and 2 land in them, frame 3 finds none and is lost;
  // frame 4 comes later, after a gap in the sequence.
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[2].sequence, testing::kFirstSeq + 4);
  EXPECT_EQ(dev->counters().paced_drops, 1u);
  EXPECT_EQ(src->stats().driver_dropped, 1u);
}

TEST(FakeV4l2Replay, DifferentFrameSizesAreRefused) {
  auto frames = mjpeg_frames(2);
  frames[1].width = 320;
  std::unique_ptr<FakeV4l2Device> dev;
  Status s = FakeV4l2Device::from_frames(frames, FakeV4l2Config{}, &dev);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("frame 1"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace mother::capture
