#include "capture/v4l2_sys.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <utility>

namespace mother::capture {
namespace {

class RealV4l2Sys final : public V4l2Sys {
 public:
  int open(const char* path, int flags) override { return ::open(path, flags); }
  int close(int fd) override { return ::close(fd); }
  int ioctl(int fd, unsigned long request, void* arg) override { return ::ioctl(fd, request, arg); }
  void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) override {
    return ::mmap(addr, length, prot, flags, fd, offset);
  }
  int munmap(void* addr, size_t length) override { return ::munmap(addr, length); }
  int poll(pollfd* fds, nfds_t nfds, int timeout_ms) override {
    return ::poll(fds, nfds, timeout_ms);
  }
};

}  // namespace

V4l2Sys* real_v4l2_sys() {
  static RealV4l2Sys sys;
  return &sys;
}

int v4l2_xioctl(V4l2Sys* sys, int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = sys->ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

V4l2Fd& V4l2Fd::operator=(V4l2Fd&& o) noexcept {
  if (this != &o) {
    reset();
    sys_ = o.sys_;
    fd_ = o.release();
  }
  return *this;
}

void V4l2Fd::reset() {
  if (fd_ >= 0 && sys_) {
    int saved = errno;  // closing must not clobber the errno of the failure being reported
    sys_->close(fd_);
    errno = saved;
  }
  fd_ = -1;
}

V4l2Mapping::V4l2Mapping(V4l2Mapping&& o) noexcept
    : sys_(o.sys_), addr_(std::exchange(o.addr_, nullptr)), length_(std::exchange(o.length_, 0)) {}

V4l2Mapping& V4l2Mapping::operator=(V4l2Mapping&& o) noexcept {
  if (this != &o) {
    reset();
    sys_ = o.sys_;
    addr_ = std::exchange(o.addr_, nullptr);
    length_ = std::exchange(o.length_, 0);
  }
  return *this;
}

void V4l2Mapping::reset() {
  if (addr_ && sys_) {
    int saved = errno;
    sys_->munmap(addr_, length_);
    errno = saved;
  }
  addr_ = nullptr;
  length_ = 0;
}

}  // namespace mother::capture
