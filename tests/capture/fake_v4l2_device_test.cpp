// The fake V4L2 device on its own, driven by raw ioctls: it must refuse what a vb2 driver refuses,
// or the V4L2 source could pass tests against it and still fail on a camera.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>

#include "capture/fake_v4l2.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

class FakeV4l2Raw : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(
        FakeV4l2Device::from_frames(testing::mjpeg_frames(2), FakeV4l2Config{}, &dev_).ok());
    fd_ = dev_->open("/dev/video0", O_RDWR | O_NONBLOCK);
    ASSERT_GE(fd_, 0);
  }
  void TearDown() override { dev_->close(fd_); }

  // Returns errno of a failing ioctl, 0 on success.
  int call(unsigned long req, void* arg, int fd = -1) {
    return dev_->ioctl(fd < 0 ? fd_ : fd, req, arg) == 0 ? 0 : errno;
  }
  int reqbufs(uint32_t count, int fd = -1) {
    v4l2_requestbuffers r{};
    r.count = count;
    r.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    r.memory = V4L2_MEMORY_MMAP;
    int e = call(VIDIOC_REQBUFS, &r, fd);
    granted_ = r.count;
    return e;
  }
  int qbuf(uint32_t i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    return call(VIDIOC_QBUF, &b);
  }
  int dqbuf(v4l2_buffer* b) {
    *b = {};
    b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b->memory = V4L2_MEMORY_MMAP;
    return call(VIDIOC_DQBUF, b);
  }

  std::unique_ptr<FakeV4l2Device> dev_;
  int fd_ = -1;
  uint32_t granted_ = 0;
};

TEST_F(FakeV4l2Raw, RefusesWhatVb2Refuses) {
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  EXPECT_EQ(call(VIDIOC_STREAMON, &type), EINVAL);  // no buffers yet
  EXPECT_EQ(call(0xdeadbeef, &type), ENOTTY);
  EXPECT_EQ(dev_->ioctl(fd_ + 77, VIDIOC_STREAMON, &type), -1);
  EXPECT_EQ(errno, EBADF);
  v4l2_requestbuffers user{};
  user.count = 2;
  user.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  user.memory = V4L2_MEMORY_USERPTR;
  EXPECT_EQ(call(VIDIOC_REQBUFS, &user), EINVAL);  // MMAP only
  ASSERT_EQ(reqbufs(1), 0);
  EXPECT_EQ(granted_, 2u);  // clamped to min_buffers
  // A second fd cannot take the queue over.
  int other = dev_->open("/dev/video0", O_RDWR);
  EXPECT_EQ(reqbufs(2, other), EBUSY);
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  EXPECT_EQ(call(VIDIOC_S_FMT, &f, other), EBUSY);
  EXPECT_EQ(call(VIDIOC_G_FMT, &f, other), 0);
  dev_->close(other);
  // mmap: only offsets QUERYBUF gave, MAP_SHARED.
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = 1;
  ASSERT_EQ(call(VIDIOC_QUERYBUF, &b), 0);
  EXPECT_EQ(dev_->mmap(nullptr, b.length, PROT_READ, MAP_SHARED, fd_, b.m.offset + 1), MAP_FAILED);
  EXPECT_EQ(dev_->mmap(nullptr, b.length, PROT_READ, MAP_PRIVATE, fd_, b.m.offset), MAP_FAILED);
  void* p = dev_->mmap(nullptr, b.length, PROT_READ, MAP_SHARED, fd_, b.m.offset);
  ASSERT_NE(p, MAP_FAILED);
  EXPECT_EQ(reqbufs(0), EBUSY);  // still mapped
  EXPECT_EQ(qbuf(1), 0);
  EXPECT_EQ(qbuf(1), EINVAL);  // already queued
  EXPECT_EQ(qbuf(5), EINVAL);
  v4l2_buffer d;
  EXPECT_EQ(dqbuf(&d), EINVAL);  // not streaming
  pollfd pf{fd_, POLLIN, 0};
  EXPECT_EQ(dev_->poll(&pf, 1, 0), 1);
  EXPECT_TRUE(pf.revents & POLLERR);
  ASSERT_EQ(call(VIDIOC_STREAMON, &type), 0);
  EXPECT_EQ(reqbufs(2), EBUSY);  // streaming
  EXPECT_EQ(call(VIDIOC_STREAMOFF, &type), 0);
  EXPECT_EQ(dev_->munmap(p, b.length), 0);
  EXPECT_EQ(dev_->munmap(p, b.length), -1);
  EXPECT_EQ(reqbufs(0), 0);
  EXPECT_EQ(dev_->counters().buffers, 0);
}

TEST_F(FakeV4l2Raw, EndOfStreamIsALastBufferThenEpipe) {
  ASSERT_EQ(reqbufs(2), 0);
  ASSERT_EQ(qbuf(0), 0);
  ASSERT_EQ(qbuf(1), 0);
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  ASSERT_EQ(call(VIDIOC_STREAMON, &type), 0);
  v4l2_buffer b;
  for (uint32_t i = 0; i < 2; ++i) {
    ASSERT_EQ(dqbuf(&b), 0);
    EXPECT_EQ(b.sequence, testing::kFirstSeq + i);
    EXPECT_GT(b.bytesused, 0u);
    EXPECT_EQ(b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK, uint32_t(V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC));
    EXPECT_EQ(int64_t(b.timestamp.tv_sec) * 1000000 + b.timestamp.tv_usec,
              testing::kFirstTs + int64_t(i) * testing::kStepTs);
    EXPECT_FALSE(b.flags & V4L2_BUF_FLAG_LAST);
    ASSERT_EQ(qbuf(b.index), 0);
  }
  ASSERT_EQ(dqbuf(&b), 0);
  EXPECT_TRUE(b.flags & V4L2_BUF_FLAG_LAST);
  EXPECT_EQ(b.bytesused, 0u);
  EXPECT_EQ(dqbuf(&b), EPIPE);
  pollfd pf{fd_, POLLIN, 0};
  EXPECT_EQ(dev_->poll(&pf, 1, 0), 1);  // readable, so the reader learns EPIPE at once
  EXPECT_TRUE(pf.revents & POLLIN);
}

TEST_F(FakeV4l2Raw, NothingReadyWithoutQueuedBuffersPollTimesOut) {
  ASSERT_EQ(reqbufs(2), 0);
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  ASSERT_EQ(call(VIDIOC_STREAMON, &type), 0);
  pollfd pf{fd_, POLLIN, 0};
  EXPECT_EQ(dev_->poll(&pf, 1, 20), 0);
  v4l2_buffer b;
  EXPECT_EQ(dqbuf(&b), EAGAIN);
  ASSERT_EQ(qbuf(0), 0);
  EXPECT_EQ(dev_->poll(&pf, 1, 20), 1);
  EXPECT_EQ(dqbuf(&b), 0);
}

TEST_F(FakeV4l2Raw, ControlsFollowTheSpec) {
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  ASSERT_EQ(call(VIDIOC_QUERYCTRL, &q), 0);
  EXPECT_EQ(q.type, uint32_t(V4L2_CTRL_TYPE_CTRL_CLASS));  // classes come first, as in the kernel
  q = {};
  q.id = 0x00981234;
  EXPECT_EQ(call(VIDIOC_QUERYCTRL, &q), EINVAL);
  v4l2_querymenu m{};
  m.id = V4L2_CID_EXPOSURE_AUTO;
  m.index = 2;
  EXPECT_EQ(call(VIDIOC_QUERYMENU, &m), EINVAL);  // a gap
  m.index = 1;
  ASSERT_EQ(call(VIDIOC_QUERYMENU, &m), 0);
  EXPECT_STREQ(reinterpret_cast<const char*>(m.name), "Manual Mode");
  v4l2_control c{V4L2_CID_EXPOSURE_ABSOLUTE, 100};
  EXPECT_EQ(call(VIDIOC_S_CTRL, &c), EACCES);  // inactive while auto exposure is on
  c = {V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL};
  ASSERT_EQ(call(VIDIOC_S_CTRL, &c), 0);
  c = {V4L2_CID_EXPOSURE_ABSOLUTE, 100};
  EXPECT_EQ(call(VIDIOC_S_CTRL, &c), 0);
  c = {V4L2_CID_EXPOSURE_ABSOLUTE, 5000};
  EXPECT_EQ(call(VIDIOC_S_CTRL, &c), ERANGE);
  c = {V4L2_CID_USER_CLASS, 0};
  EXPECT_EQ(call(VIDIOC_G_CTRL, &c), EACCES);  // classes are not values
  EXPECT_EQ(dev_->control_value(V4L2_CID_EXPOSURE_ABSOLUTE), 100);
}

}  // namespace
}  // namespace mother::capture
