// The V4L2 source's negotiation and error paths, through the fake device and the real OS.
#include "capture/v4l2_source.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <fstream>

#include "capture/fake_v4l2.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

using testing::mjpeg_frames;
using testing::yuyv_frames;

std::unique_ptr<FakeV4l2Device> fake(std::vector<Frame> frames, FakeV4l2Config cfg = {}) {
  std::unique_ptr<FakeV4l2Device> dev;
  Status s = FakeV4l2Device::from_frames(std::move(frames), cfg, &dev);
  EXPECT_TRUE(s.ok()) << s.message;
  return dev;
}

TEST(V4l2Source, NearestSizeIsTakenAndReported) {
  auto dev = fake(mjpeg_frames(3));
  SourceOptions opt;
  opt.width = 1920;
  opt.height = 1080;
  std::unique_ptr<FrameSource> src;
  Status s = open_v4l2_source("/dev/video0", opt, &src, dev.get());
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(src->info().kind, "v4l2");
  EXPECT_EQ(src->info().name, "/dev/video0");
  EXPECT_EQ(src->info().width, 160);
  EXPECT_EQ(src->info().height, 120);
  ASSERT_TRUE(src->start().ok());
  Frame f;
  ASSERT_TRUE(src->next(&f, 100).ok());
  EXPECT_EQ(f.width, 160);
  EXPECT_EQ(f.height, 120);
}

TEST(V4l2Source, GrantedBufferCountIsReported) {
  FakeV4l2Config cfg;
  cfg.min_buffers = 2;
  cfg.max_buffers = 4;
  auto dev = fake(mjpeg_frames(3), cfg);
  for (auto [asked, granted] : {std::pair{1, 2}, {3, 3}, {16, 4}}) {
    SourceOptions opt;
    opt.buffer_count = asked;
    std::unique_ptr<FrameSource> src;
    ASSERT_TRUE(open_v4l2_source("/dev/video0", opt, &src, dev.get()).ok());
    EXPECT_EQ(src->info().buffer_count, granted) << asked;
    EXPECT_EQ(dev->counters().mapped, granted);
  }
  SourceOptions bad;
  bad.buffer_count = 0;
  std::unique_ptr<FrameSource> src;
  EXPECT_EQ(open_v4l2_source("/dev/video0", bad, &src, dev.get()).code, Status::kBadInput);
}

TEST(V4l2Source, FpsIsSetAfterTheFormatAndReadBack) {
  auto dev = fake(mjpeg_frames(3));
  SourceOptions opt;
  opt.fps = 60;  // the fake only has 30: the driver rounds, G_PARM tells
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_v4l2_source("/dev/video0", opt, &src, dev.get()).ok());
  EXPECT_NEAR(src->info().fps, 30.0, 0.01);
}

TEST(V4l2Source, UnofferedFourccIsUnsupportedAndListsTheOffer) {
  auto dev = fake(mjpeg_frames(3));
  SourceOptions opt;
  opt.fourcc = kFourccYUYV;
  std::unique_ptr<FrameSource> src;
  Status s = open_v4l2_source("/dev/video0", opt, &src, dev.get());
  EXPECT_EQ(s.code, Status::kUnsupported);
  EXPECT_NE(s.message.find("YUYV"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("MJPG 160x120"), std::string::npos) << s.message;
  opt.fourcc = kFourccMJPG;
  EXPECT_TRUE(open_v4l2_source("/dev/video0", opt, &src, dev.get()).ok());
}

TEST(V4l2Source, NonexistentDeviceIsEnoentNamingThePath) {
  std::unique_ptr<FrameSource> src;
  Status s = open_v4l2_source("/dev/video97", SourceOptions{}, &src);  // the real OS
  EXPECT_EQ(s.code, ENOENT);
  EXPECT_NE(s.message.find("/dev/video97"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("No such file or directory"), std::string::npos) << s.message;
  EXPECT_EQ(s.exit_code(), 2);
  auto dev = fake(mjpeg_frames(2));
  s = open_v4l2_source("/dev/video5", SourceOptions{}, &src, dev.get());
  EXPECT_EQ(s.code, ENOENT);
  EXPECT_NE(s.message.find("/dev/video5"), std::string::npos);
}

TEST(V4l2Source, RegularFileIsNotAV4l2Device) {
  std::string path = ::testing::TempDir() + "not_a_camera.txt";
  { std::ofstream(path) << "hello"; }
  std::unique_ptr<FrameSource> src;
  Status s = open_v4l2_source(path, SourceOptions{}, &src);
  EXPECT_EQ(s.code, ENOTTY);
  EXPECT_NE(s.message.find(path), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("VIDIOC_QUERYCAP"), std::string::npos) << s.message;
}

TEST(V4l2Source, MetadataNodeIsRejected) {
  FakeV4l2Config cfg;
  cfg.capture_node = false;
  auto dev = fake(mjpeg_frames(2), cfg);
  std::unique_ptr<FrameSource> src;
  Status s = open_v4l2_source("/dev/video0", SourceOptions{}, &src, dev.get());
  EXPECT_EQ(s.code, Status::kUnsupported);
  EXPECT_NE(s.message.find("not a video capture node"), std::string::npos) << s.message;
}

TEST(V4l2Source, BusyDeviceRefusesASecondStreamer) {
  auto dev = fake(mjpeg_frames(3));
  std::unique_ptr<FrameSource> a, b;
  ASSERT_TRUE(open_v4l2_source("/dev/video0", SourceOptions{}, &a, dev.get()).ok());
  Status s = open_v4l2_source("/dev/video0", SourceOptions{}, &b, dev.get());
  EXPECT_EQ(s.code, EBUSY);  // S_FMT while the first one owns buffers
  EXPECT_NE(s.message.find("in use"), std::string::npos) << s.message;
}

TEST(V4l2Source, NextBeforeStartAndTimeouts) {
  auto dev = fake(mjpeg_frames(1));
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_v4l2_source("/dev/video0", SourceOptions{}, &src, dev.get()).ok());
  Frame f;
  EXPECT_EQ(src->next(&f, 10).code, EINVAL);
  ASSERT_TRUE(src->start().ok());
  ASSERT_TRUE(src->next(&f, 10).ok());
  EXPECT_TRUE(src->next(&f, 10).is_end());
}

TEST(V4l2ChooseFormat, PrefersMjpgAtTheLargestSizeWithin720p) {
  FormatDescription yuyv{kFourccYUYV, "YUYV", {{640, 480, {30}}, {1280, 720, {10}}}};
  FormatDescription mjpg{kFourccMJPG,
                         "MJPG",
                         {{640, 480, {30}}, {1920, 1080, {30}}, {1280, 720, {30}}, {320, 240, {}}}};
  V4l2FormatChoice current{kFourccYUYV, 640, 480};
  SourceOptions o;
  auto c = choose_v4l2_format({yuyv, mjpg}, current, o);
  EXPECT_EQ(c.fourcc, kFourccMJPG);
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 720);
  // Without MJPG: the current format, largest within 720p.
  c = choose_v4l2_format({yuyv}, current, o);
  EXPECT_EQ(c.fourcc, kFourccYUYV);
  EXPECT_EQ(c.width, 1280);
  // Requested values win.
  o.fourcc = kFourccYUYV;
  o.width = 320;
  o.height = 200;
  c = choose_v4l2_format({yuyv, mjpg}, current, o);
  EXPECT_EQ(c.fourcc, kFourccYUYV);
  EXPECT_EQ(c.width, 320);
  EXPECT_EQ(c.height, 200);
  // Only sizes above 720p: the smallest; nothing listed: the current size.
  FormatDescription big{kFourccMJPG, "MJPG", {{3840, 2160, {}}, {1920, 1080, {}}}};
  c = choose_v4l2_format({big}, current, SourceOptions{});
  EXPECT_EQ(c.width, 1920);
  c = choose_v4l2_format({}, current, SourceOptions{});
  EXPECT_EQ(c.fourcc, kFourccYUYV);
  EXPECT_EQ(c.width, 640);
}

TEST(V4l2Mjpeg, CompletenessNeedsSoiAndEoiNearTheEnd) {
  std::vector<uint8_t> ok = mjpeg_frames(1)[0].payload;
  EXPECT_TRUE(mjpeg_looks_complete(ok.data(), ok.size()));
  std::vector<uint8_t> padded = ok;
  padded.resize(ok.size() + 100, 0);  // cameras pad after EOI
  EXPECT_TRUE(mjpeg_looks_complete(padded.data(), padded.size()));
  EXPECT_FALSE(mjpeg_looks_complete(ok.data(), ok.size() / 2));
  std::vector<uint8_t> no_soi(ok.begin() + 2, ok.end());
  EXPECT_FALSE(mjpeg_looks_complete(no_soi.data(), no_soi.size()));
  EXPECT_FALSE(mjpeg_looks_complete(ok.data(), 3));
}

}  // namespace
}  // namespace mother::capture
