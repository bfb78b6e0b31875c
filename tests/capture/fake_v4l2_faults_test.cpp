// Faults injected into the fake V4L2 device and what the real V4L2 source makes of them.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "capture/fake_v4l2.hpp"
#include "capture/v4l2_source.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

using testing::drain;
using testing::kFirstSeq;
using testing::mjpeg_frames;
using testing::yuyv_frames;

struct Outcome {
  Status open_status;
  Status end;
  std::vector<Frame> frames;
  SourceStats stats;
};

Outcome run(std::vector<Frame> frames, const std::string& faults) {
  Outcome r;
  SourceOptions opt;
  opt.faults = faults;
  std::unique_ptr<FrameSource> src;
  r.open_status = open_fake_source_from_frames(std::move(frames), "cam.mkv", opt, &src);
  if (!r.open_status.ok()) return r;
  Status s = src->start();
  if (!s.ok()) {
    r.end = s;
    return r;
  }
  r.end = drain(src.get(), &r.frames, 500);
  r.stats = src->stats();
  return r;
}

std::vector<uint64_t> sequences(const std::vector<Frame>& fs) {
  std::vector<uint64_t> out;
  for (const auto& f : fs) out.push_back(f.sequence);
  return out;
}

TEST(FakeV4l2Faults, EagainIsRetriedAndCountedAndNoFrameIsLost) {
  auto src = mjpeg_frames(15);
  Outcome r = run(src, "eagain@10x5");
  ASSERT_TRUE(r.open_status.ok()) << r.open_status.message;
  EXPECT_TRUE(r.end.is_end()) << r.end.message;
  ASSERT_EQ(r.frames.size(), 15u);
  for (size_t i = 0; i < 15; ++i) EXPECT_TRUE(r.frames[i].payload == src[i].payload) << i;
  EXPECT_EQ(r.stats.retries, 5u);
  EXPECT_EQ(r.stats.driver_dropped, 0u);
}

TEST(FakeV4l2Faults, EintrFromPollIsRetriedAndCounted) {
  Outcome r = run(mjpeg_frames(6), "eintr@2x3, eagain@4");
  EXPECT_TRUE(r.end.is_end()) << r.end.message;
  EXPECT_EQ(r.frames.size(), 6u);
  EXPECT_EQ(r.stats.retries, 4u);
}

TEST(FakeV4l2Faults, SequenceGapsCountAsDriverDrops) {
  Outcome r = run(mjpeg_frames(30), "gap@20x3,gap@25");
  EXPECT_TRUE(r.end.is_end()) << r.end.message;
  ASSERT_EQ(r.frames.size(), 30u);  // the gap loses numbers, not frames
  EXPECT_EQ(r.stats.driver_dropped, 4u);
  EXPECT_EQ(r.frames[19].sequence, kFirstSeq + 19);
  EXPECT_EQ(r.frames[20].sequence, kFirstSeq + 23);
  EXPECT_EQ(r.frames[25].sequence, kFirstSeq + 29);
}

TEST(FakeV4l2Faults, ErrorEmptyAndCorruptBuffersAreSkippedAndCounted) {
  auto src = mjpeg_frames(36);
  Outcome r = run(src, "error@30,empty@31,corrupt@32x2");
  EXPECT_TRUE(r.end.is_end()) << r.end.message;
  EXPECT_EQ(r.stats.corrupt, 4u);
  EXPECT_EQ(r.stats.delivered, 32u);
  ASSERT_EQ(r.frames.size(), 32u);
  EXPECT_EQ(r.frames[29].sequence, kFirstSeq + 29);
  EXPECT_EQ(r.frames[30].sequence, kFirstSeq + 34);  // 30..33 skipped
  EXPECT_TRUE(r.frames[30].payload == src[34].payload);
  // Skipped bad buffers are not driver drops: their sequence numbers were seen.
  EXPECT_EQ(r.stats.driver_dropped, 0u);
}

TEST(FakeV4l2Faults, ShortUncompressedFramesAreCorrupt) {
  Outcome r = run(yuyv_frames(5), "corrupt@1");
  EXPECT_TRUE(r.end.is_end()) << r.end.message;
  EXPECT_EQ(r.frames.size(), 4u);
  EXPECT_EQ(r.stats.corrupt, 1u);
}

TEST(FakeV4l2Faults, EnodevEndsWithAClearErrorAfterEveryEarlierFrame) {
  auto src = mjpeg_frames(50);
  Outcome r = run(src, "enodev@40");
  ASSERT_TRUE(r.open_status.ok());
  EXPECT_EQ(r.end.code, ENODEV);
  EXPECT_NE(r.end.message.find("fake:cam.mkv"), std::string::npos) << r.end.message;
  EXPECT_NE(r.end.message.find("No such device"), std::string::npos) << r.end.message;
  ASSERT_EQ(r.frames.size(), 40u);
  for (size_t i = 0; i < 40; ++i) EXPECT_TRUE(r.frames[i].payload == src[i].payload) << i;
  EXPECT_EQ(r.end.exit_code(), 2);
}

TEST(FakeV4l2Faults, EnodevDeviceFailsEveryIoctlAndStaysEnded) {
  FakeV4l2Config cfg;
  cfg.faults = "enodev@1";
  std::unique_ptr<FakeV4l2Device> dev;
  ASSERT_TRUE(FakeV4l2Device::from_frames(mjpeg_frames(3), cfg, &dev).ok());
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_v4l2_source(cfg.device_path, SourceOptions{}, &src, dev.get()).ok());
  ASSERT_TRUE(src->start().ok());
  Frame f;
  ASSERT_TRUE(src->next(&f, 100).ok());
  Status s = src->next(&f, 100);
  EXPECT_EQ(s.code, ENODEV);
  EXPECT_NE(s.message.find("/dev/video0"), std::string::npos) << s.message;
  EXPECT_EQ(src->next(&f, 100).code, ENODEV);  // stays over
  EXPECT_TRUE(src->stop().ok());               // STREAMOFF's ENODEV is not an error
  src.reset();
  EXPECT_EQ(dev->counters().open_fds, 0);
  EXPECT_EQ(dev->counters().mapped, 0);
  // The node vanished.
  EXPECT_EQ(open_v4l2_source(cfg.device_path, SourceOptions{}, &src, dev.get()).code, ENOENT);
}

TEST(FakeV4l2Faults, EioEndsTheStreamWithAnError) {
  Outcome r = run(mjpeg_frames(8), "eio@5");
  EXPECT_EQ(r.end.code, EIO);
  EXPECT_EQ(r.frames.size(), 5u);
  EXPECT_NE(r.end.message.find("Input/output error"), std::string::npos) << r.end.message;
}

TEST(FakeV4l2Faults, EbusyAtOpenNamesTheDeviceWithExitCode2) {
  Outcome r = run(mjpeg_frames(3), "ebusy");
  EXPECT_EQ(r.open_status.code, EBUSY);
  EXPECT_EQ(r.open_status.exit_code(), 2);
  EXPECT_NE(r.open_status.message.find("fake:cam.mkv"), std::string::npos) << r.open_status.message;
  EXPECT_NE(r.open_status.message.find("busy"), std::string::npos) << r.open_status.message;
}

TEST(FakeV4l2Faults, BlackFramesReplaceTheImageInTheSameFormat) {
  auto src = mjpeg_frames(8);
  Outcome r = run(src, "black@2x3");
  EXPECT_TRUE(r.end.is_end());
  ASSERT_EQ(r.frames.size(), 8u);
  EXPECT_TRUE(r.frames[1].payload == src[1].payload);
  EXPECT_TRUE(r.frames[5].payload == src[5].payload);
  for (int i = 2; i < 5; ++i) {
    cv::Mat img = cv::imdecode(r.frames[i].payload, cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty());
    EXPECT_EQ(img.cols, 160);
    EXPECT_EQ(img.rows, 120);
    EXPECT_LT(cv::mean(img)[0] + cv::mean(img)[1] + cv::mean(img)[2], 3.0);
    EXPECT_EQ(r.frames[i].sequence, kFirstSeq + uint64_t(i));
  }
  Outcome y = run(yuyv_frames(3), "black@1");
  ASSERT_EQ(y.frames.size(), 3u);
  const auto& p = y.frames[1].payload;
  ASSERT_EQ(p.size(), 64u * 48 * 2);
  EXPECT_EQ(p[0], 0);
  EXPECT_EQ(p[1], 128);
  EXPECT_EQ(p[3], 128);
}

TEST(FakeV4l2Faults, AllFaultsTogether) {
  auto src = mjpeg_frames(60);
  Outcome r = run(src, "eagain@10x5,gap@20x3,error@30,empty@31,corrupt@32,enodev@40,black@35x2");
  EXPECT_EQ(r.end.code, ENODEV) << r.end.message;
  std::string seqs;
  for (const auto& f : r.frames) seqs += std::to_string(f.sequence) + " ";
  EXPECT_EQ(r.frames.size(), 37u) << seqs;  // 40 minus three bad buffers
  EXPECT_EQ(r.stats.retries, 5u);
  EXPECT_EQ(r.stats.driver_dropped, 3u);
  EXPECT_EQ(r.stats.corrupt, 3u);
}

TEST(FakeV4l2Faults, BadScriptsAreBadInputWithTheOffendingItem) {
  for (const char* bad : {"eagain", "boom@3", "gap@x3", "error@3x0", "enodev@4x2", "eagain@1,,",
                          "black@-1", "corrupt@3y"}) {
    std::vector<FakeFault> f;
    Status s = parse_fake_faults(bad, &f);
    EXPECT_EQ(s.code, Status::kBadInput) << bad;
    EXPECT_NE(s.message.find("bad fault"), std::string::npos) << s.message;
    Outcome r = run(mjpeg_frames(2), bad);
    EXPECT_EQ(r.open_status.code, Status::kBadInput) << bad;
    EXPECT_NE(r.open_status.message.find("fake:cam.mkv"), std::string::npos)
        << r.open_status.message;
  }
  std::vector<FakeFault> f;
  ASSERT_TRUE(parse_fake_faults(" EAGAIN@10x5 , gap@20x3,ebusy,enodev@40", &f).ok());
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0].kind, FakeFault::Kind::kEagain);
  EXPECT_EQ(f[0].frame, 10u);
  EXPECT_EQ(f[0].count, 5u);
  EXPECT_EQ(f[1].kind, FakeFault::Kind::kGap);
  EXPECT_EQ(f[2].kind, FakeFault::Kind::kEbusy);
  EXPECT_EQ(f[3].kind, FakeFault::Kind::kEnodev);
  EXPECT_EQ(f[3].count, 1u);
  f.clear();
  EXPECT_TRUE(parse_fake_faults("", &f).ok());
  EXPECT_TRUE(f.empty());
}

TEST(FakeV4l2Faults, RecordedCorruptFramesComeBackFlaggedAndAreSkipped) {
  auto src = mjpeg_frames(4);
  src[2].corrupt = true;
  Outcome r = run(src, "");
  EXPECT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.stats.corrupt, 1u);
  EXPECT_EQ(sequences(r.frames), (std::vector<uint64_t>{kFirstSeq, kFirstSeq + 1, kFirstSeq + 3}));
}

}  // namespace
}  // namespace mother::capture
