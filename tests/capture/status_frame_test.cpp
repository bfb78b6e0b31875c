#include <gtest/gtest.h>

#include "capture/frame.hpp"
#include "capture/source.hpp"
#include "base/status.hpp"

namespace mother::capture {
namespace {

TEST(Status, ErrnoMessageNamesContextAndErrnoText) {
  Status s = Status::Errno(ENOENT, "/dev/video9");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message, "/dev/video9: No such file or directory");
  EXPECT_EQ(s.exit_code(), 2);
  EXPECT_EQ(Status::Errno(EIO, "x").exit_code(), 1);
  EXPECT_EQ(Status::End().exit_code(), 0);
  EXPECT_TRUE(Status::Error(ETIMEDOUT, "t").is_timeout());
}

TEST(Fourcc, RoundTripsAndSizes) {
  EXPECT_EQ(fourcc_to_string(kFourccMJPG), "MJPG");
  EXPECT_EQ(fourcc_from_string("yuyv"), kFourccYUYV);
  EXPECT_EQ(fourcc_from_string("H264"), 0u);
  EXPECT_EQ(image_bytes(kFourccYUYV, 640, 480, 0), 640u * 480 * 2);
  EXPECT_EQ(image_bytes(kFourccNV12, 640, 480, 0), 640u * 480 * 3 / 2);
  EXPECT_EQ(image_bytes(kFourccMJPG, 640, 480, 0), 0u);
}

TEST(SourceOptions, CheckExplainsWhatIsWrong) {
  SourceOptions o;
  std::string why;
  EXPECT_TRUE(o.check(&why));
  o.width = 640;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("size"), std::string::npos);
  o.height = 480;
  o.buffer_count = 1;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("buffer"), std::string::npos);
}

TEST(OpenSource, UnknownSpecIsBadInputNamingIt) {
  std::unique_ptr<FrameSource> src;
  Status s = open_source("bogus:thing", {}, &src);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("bogus:thing"), std::string::npos);
  EXPECT_EQ(s.exit_code(), 2);
}

TEST(OpenSource, FakeSpecRejectsUnknownQuery) {
  std::unique_ptr<FrameSource> src;
  Status s = open_source("fake:/tmp/x.mkv?speed=2", {}, &src);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("faults"), std::string::npos);
}

TEST(OpenSource, MissingDeviceNamesTheDeviceAndErrno) {
  std::unique_ptr<FrameSource> src;
  Status s = open_source("/dev/video99", {}, &src);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("/dev/video99"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("No such file or directory"), std::string::npos) << s.message;
  EXPECT_EQ(s.exit_code(), 2);
}

}  // namespace
}  // namespace mother::capture
