// Device enumeration over an injected /dev directory and sys (fake devices behind a dispatcher).
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <map>

#include "capture/devices.hpp"
#include "capture/fake_v4l2.hpp"
#include "capture/v4l2_source.hpp"
#include "tests/capture/fake_v4l2_test_util.hpp"

namespace mother::capture {
namespace {

// Routes each path to its fake device and each fd back to the device that issued it.
class MultiSys final : public V4l2Sys {
 public:
  std::map<std::string, FakeV4l2Device*> by_path;
  std::map<std::string, int> open_errno;  // paths whose open fails with this errno

  int open(const char* path, int flags) override {
    if (auto e = open_errno.find(path); e != open_errno.end()) return errno = e->second, -1;
    auto it = by_path.find(path);
    if (it == by_path.end()) return errno = ENOENT, -1;
    int fd = it->second->open(path, flags);
    if (fd >= 0) by_fd_[fd] = it->second;
    return fd;
  }
  int close(int fd) override {
    int r = dev(fd) ? dev(fd)->close(fd) : (errno = EBADF, -1);
    by_fd_.erase(fd);
    return r;
  }
  int ioctl(int fd, unsigned long req, void* arg) override {
    return dev(fd) ? dev(fd)->ioctl(fd, req, arg) : (errno = EBADF, -1);
  }
  void* mmap(void* a, size_t l, int p, int f, int fd, off_t o) override {
    return dev(fd) ? dev(fd)->mmap(a, l, p, f, fd, o) : (errno = EBADF, MAP_FAILED);
  }
  int munmap(void*, size_t) override { return errno = EINVAL, -1; }  // not used by listings
  int poll(pollfd*, nfds_t, int) override { return errno = EINVAL, -1; }
  size_t open_fds() const { return by_fd_.size(); }

 private:
  FakeV4l2Device* dev(int fd) {
    auto it = by_fd_.find(fd);
    return it == by_fd_.end() ? nullptr : it->second;
  }
  std::map<int, FakeV4l2Device*> by_fd_;
};

class V4l2Devices : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "v4l2_devices_" + std::to_string(::getpid());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    for (const char* n :
         {"video0", "video1", "video2", "video3", "video10", "videoX", "v4l-subdev0", "media0"})
      std::ofstream(dir_ + "/" + n) << "";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::unique_ptr<FakeV4l2Device> make(const std::string& node, std::vector<Frame> frames,
                                       int first_fd, bool capture = true) {
    FakeV4l2Config cfg;
    cfg.device_path = dir_ + "/" + node;
    cfg.first_fd = first_fd;
    cfg.capture_node = capture;
    std::unique_ptr<FakeV4l2Device> dev;
    EXPECT_TRUE(FakeV4l2Device::from_frames(std::move(frames), cfg, &dev).ok());
    sys_.by_path[cfg.device_path] = dev.get();
    return dev;
  }

  std::string dir_;
  MultiSys sys_;
};

TEST_F(V4l2Devices, ListsCaptureNodesInNumericOrderWithErrorsAndSkipsMetadata) {
  auto cam = make("video0", testing::mjpeg_frames(2), 1000);
  auto meta = make("video1", testing::mjpeg_frames(2), 2000, /*capture=*/false);
  auto yuyv = make("video3", testing::yuyv_frames(2), 3000);
  sys_.open_errno[dir_ + "/video2"] = EACCES;
  sys_.open_errno[dir_ + "/video10"] = EBUSY;
  std::vector<DeviceDescription> devs;
  ASSERT_TRUE(list_v4l2_devices(dir_, &sys_, &devs).ok());
  ASSERT_EQ(devs.size(), 4u);
  EXPECT_EQ(devs[0].spec, "v4l2:" + dir_ + "/video0");
  EXPECT_EQ(devs[1].spec, "v4l2:" + dir_ + "/video2");
  EXPECT_EQ(devs[2].spec, "v4l2:" + dir_ + "/video3");
  EXPECT_EQ(devs[3].spec, "v4l2:" + dir_ + "/video10");

  const DeviceDescription& d = devs[0];
  EXPECT_EQ(d.backend, "v4l2");
  EXPECT_EQ(d.name, "mother fake V4L2");
  EXPECT_EQ(d.driver, "mother-fake");
  EXPECT_EQ(d.bus, "platform:mother-fake");
  EXPECT_TRUE(d.error.empty()) << d.error;
  ASSERT_EQ(d.formats.size(), 1u);
  EXPECT_EQ(d.formats[0].fourcc, kFourccMJPG);
  EXPECT_EQ(d.formats[0].description, "Motion-JPEG");
  ASSERT_EQ(d.formats[0].sizes.size(), 1u);
  EXPECT_EQ(d.formats[0].sizes[0].width, 160);
  EXPECT_EQ(d.formats[0].sizes[0].height, 120);
  ASSERT_EQ(d.formats[0].sizes[0].fps.size(), 1u);
  EXPECT_NEAR(d.formats[0].sizes[0].fps[0], 30.0, 0.01);
  EXPECT_EQ(d.controls.size(), 7u);

  EXPECT_NE(devs[1].error.find("Permission denied"), std::string::npos) << devs[1].error;
  EXPECT_NE(devs[1].error.find("video2"), std::string::npos) << devs[1].error;
  EXPECT_EQ(devs[2].formats.at(0).fourcc, kFourccYUYV);
  EXPECT_EQ(devs[2].formats.at(0).sizes.at(0).width, 64);
  EXPECT_NE(devs[3].error.find("Device or resource busy"), std::string::npos);
  EXPECT_EQ(sys_.open_fds(), 0u);  // every node closed again
}

TEST_F(V4l2Devices, ListingWorksWhileAnotherFdStreams) {
  auto cam = make("video0", testing::mjpeg_frames(3), 1000);
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_v4l2_source(dir_ + "/video0", SourceOptions{}, &src, cam.get()).ok());
  ASSERT_TRUE(src->start().ok());
  std::vector<DeviceDescription> devs;
  ASSERT_TRUE(list_v4l2_devices(dir_, &sys_, &devs).ok());
  ASSERT_FALSE(devs.empty());
  EXPECT_TRUE(devs[0].error.empty()) << devs[0].error;
  EXPECT_EQ(devs[0].formats.size(), 1u);
  Frame f;
  EXPECT_TRUE(src->next(&f, 100).ok());
}

TEST(V4l2DevicesReal, MissingDirectoryOrNoDevicesIsOkAndEmpty) {
  std::vector<DeviceDescription> devs;
  EXPECT_TRUE(list_v4l2_devices("/nonexistent-dir-for-mother", nullptr, &devs).ok());
  EXPECT_TRUE(devs.empty());
  // The machine's own /dev: whatever is there, the call succeeds and only lists video nodes.
  ASSERT_TRUE(list_v4l2_devices(&devs).ok());
  for (const auto& d : devs) EXPECT_EQ(d.spec.rfind("v4l2:/dev/video", 0), 0u) << d.spec;
}

}  // namespace
}  // namespace mother::capture
