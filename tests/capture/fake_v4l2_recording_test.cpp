// The fake V4L2 device playing a real Matroska recording (RecordingWriter → open_fake_source).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "capture/fake_v4l2.hpp"
#include "capture/recording.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

class FakeV4l2Recording : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "fake_v4l2_rec_" + std::to_string(::getpid());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::vector<Frame>& frames, const std::string& name) {
    SourceInfo info;
    info.kind = "v4l2";
    info.name = "/dev/video0";
    info.fourcc = frames[0].fourcc;
    info.width = frames[0].width;
    info.height = frames[0].height;
    info.stride = frames[0].stride;
    info.fps = 30;
    std::string path = dir_ + "/" + name;
    RecordingWriter w;
    Status s = w.open(path, info);
    EXPECT_TRUE(s.ok()) << s.message;
    for (const auto& f : frames) EXPECT_TRUE(w.write(f).ok());
    EXPECT_TRUE(w.close().ok());
    return path;
  }

  std::string dir_;
};

TEST_F(FakeV4l2Recording, ReplaysAnMkvByteIdenticallyThroughTheV4l2Code) {
  auto frames = testing::mjpeg_frames(12);
  std::string path = write(frames, "cam.mkv");
  std::unique_ptr<FrameSource> src;
  Status s = open_fake_source(path, SourceOptions{}, &src);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(src->info().kind, "fake");
  EXPECT_EQ(src->info().name, "fake:" + path);
  EXPECT_EQ(src->info().fourcc, kFourccMJPG);
  EXPECT_EQ(src->info().width, 160);
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  s = testing::drain(src.get(), &got);
  EXPECT_TRUE(s.is_end()) << s.message;
  ASSERT_EQ(got.size(), frames.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].sequence, frames[i].sequence) << i;
    EXPECT_EQ(got[i].timestamp_us, frames[i].timestamp_us) << i;
    EXPECT_TRUE(got[i].payload == frames[i].payload) << i;
  }
}

TEST_F(FakeV4l2Recording, YuyvRecordingWithFaults) {
  auto frames = testing::yuyv_frames(10);
  std::string path = write(frames, "yuyv.mkv");
  SourceOptions opt;
  opt.faults = "gap@3x2,empty@5,enodev@8";
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_fake_source(path, opt, &src).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  Status s = testing::drain(src.get(), &got);
  EXPECT_EQ(s.code, ENODEV);
  EXPECT_NE(s.message.find("fake:" + path), std::string::npos) << s.message;
  ASSERT_EQ(got.size(), 7u);
  EXPECT_TRUE(got[0].payload == frames[0].payload);
  EXPECT_EQ(src->stats().driver_dropped, 2u);
  EXPECT_EQ(src->stats().corrupt, 1u);
}

TEST_F(FakeV4l2Recording, OpenSourceFakeSpecCarriesTheFaults) {
  auto frames = testing::mjpeg_frames(6);
  std::string path = write(frames, "spec.mkv");
  std::unique_ptr<FrameSource> src;
  Status s = open_source("fake:" + path + "?faults=enodev@3", SourceOptions{}, &src);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(src->info().kind, "fake");
  EXPECT_EQ(src->info().tags.at("fake_faults"), "enodev@3");
  ASSERT_TRUE(src->start().ok());
  std::vector<Frame> got;
  s = testing::drain(src.get(), &got);
  EXPECT_EQ(s.code, ENODEV) << s.message;
  EXPECT_EQ(got.size(), 3u);
}

TEST_F(FakeV4l2Recording, MissingRecordingNamesTheFile) {
  std::unique_ptr<FrameSource> src;
  Status s = open_fake_source(dir_ + "/nope.mkv", SourceOptions{}, &src);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("nope.mkv"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace mother::capture
