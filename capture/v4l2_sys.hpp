// capture/v4l2_sys.hpp — the syscall seam of the V4L2 backend.
//
// Every call the V4L2 code makes on a device (open, close, ioctl, mmap, munmap, poll) goes
// through a V4l2Sys, so the very same source code runs against the kernel (real_v4l2_sys()) and
// against the fake device (capture/fake_v4l2.hpp) that replays recordings. Semantics are the
// C library's: failure returns -1 (MAP_FAILED for mmap) and sets errno.
//
//   V4l2Sys* sys = real_v4l2_sys();
//   V4l2Fd fd(sys, sys->open("/dev/video0", O_RDWR | O_NONBLOCK | O_CLOEXEC));
//   if (!fd.valid()) return Status::Errno(errno, "/dev/video0: open");
//   v4l2_capability cap{};
//   if (v4l2_xioctl(sys, fd.get(), VIDIOC_QUERYCAP, &cap) < 0) ...
//
// Pitfalls: read errno right after the failing call (any other call may overwrite it).
// v4l2_xioctl() retries EINTR, which is right for set-up ioctls; the streaming loop calls
// sys->ioctl() itself so that it can count retries. A V4l2Sys must outlive every V4l2Fd and
// V4l2Mapping made with it.
// Threads: the real seam (real_v4l2_sys()) is stateless and shared; a fake's state is its own.
#pragma once

#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace mother::capture {

class V4l2Sys {
 public:
  virtual ~V4l2Sys() = default;
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* addr, size_t length) = 0;
  virtual int poll(pollfd* fds, nfds_t nfds, int timeout_ms) = 0;
};

// The operating system (process-wide, stateless, never null).
V4l2Sys* real_v4l2_sys();

// ioctl() retried while it fails with EINTR.
int v4l2_xioctl(V4l2Sys* sys, int fd, unsigned long request, void* arg);

// Owns a device file descriptor; closes it through the same sys.
class V4l2Fd {
 public:
  V4l2Fd() = default;
  V4l2Fd(V4l2Sys* sys, int fd) : sys_(sys), fd_(fd) {}
  ~V4l2Fd() { reset(); }
  V4l2Fd(V4l2Fd&& o) noexcept : sys_(o.sys_), fd_(o.release()) {}
  V4l2Fd& operator=(V4l2Fd&& o) noexcept;
  V4l2Fd(const V4l2Fd&) = delete;
  V4l2Fd& operator=(const V4l2Fd&) = delete;

  bool valid() const { return fd_ >= 0; }
  int get() const { return fd_; }
  int release() {
    int f = fd_;
    fd_ = -1;
    return f;
  }
  void reset();

 private:
  V4l2Sys* sys_ = nullptr;
  int fd_ = -1;
};

// Owns one mmap()ed buffer; unmaps it through the same sys.
class V4l2Mapping {
 public:
  V4l2Mapping() = default;
  V4l2Mapping(V4l2Sys* sys, void* addr, size_t length) : sys_(sys), addr_(addr), length_(length) {}
  ~V4l2Mapping() { reset(); }
  V4l2Mapping(V4l2Mapping&& o) noexcept;
  V4l2Mapping& operator=(V4l2Mapping&& o) noexcept;
  V4l2Mapping(const V4l2Mapping&) = delete;
  V4l2Mapping& operator=(const V4l2Mapping&) = delete;

  const unsigned char* data() const { return static_cast<const unsigned char*>(addr_); }
  size_t size() const { return length_; }
  bool valid() const { return addr_ != nullptr; }
  void reset();

 private:
  V4l2Sys* sys_ = nullptr;
  void* addr_ = nullptr;
  size_t length_ = 0;
};

}  // namespace mother::capture
