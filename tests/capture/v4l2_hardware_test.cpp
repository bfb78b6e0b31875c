// A real camera, when this machine has one at /dev/video0; skipped otherwise.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "capture/v4l2_source.hpp"

namespace mother::capture {
namespace {

TEST(V4l2Hardware, Video0DeliversFramesWhenPresent) {
  struct stat st {};
  if (::stat("/dev/video0", &st) != 0 || !S_ISCHR(st.st_mode))
    GTEST_SKIP() << "no /dev/video0 on this machine";
  std::unique_ptr<FrameSource> src;
  Status s = open_v4l2_source("/dev/video0", SourceOptions{}, &src);
  if (s.code == Status::kUnsupported) GTEST_SKIP() << s.message;  // not a capture node
  if (s.code == EBUSY || s.code == EACCES) GTEST_SKIP() << s.message;
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_GT(src->info().width, 0);
  EXPECT_GE(src->info().buffer_count, 1);
  ASSERT_TRUE(src->start().ok());
  int got = 0;
  uint64_t last_seq = 0;
  int64_t last_ts = 0;
  for (int i = 0; i < 60 && got < 10; ++i) {
    Frame f;
    s = src->next(&f, 2000);
    if (s.is_timeout()) continue;
    ASSERT_TRUE(s.ok()) << s.message;
    if (got > 0) {
      EXPECT_GT(f.sequence, last_seq);
      EXPECT_GT(f.timestamp_us, last_ts);
    }
    last_seq = f.sequence;
    last_ts = f.timestamp_us;
    EXPECT_FALSE(f.payload.empty());
    ++got;
  }
  EXPECT_EQ(got, 10);
  EXPECT_TRUE(src->stop().ok());
}

}  // namespace
}  // namespace mother::capture
