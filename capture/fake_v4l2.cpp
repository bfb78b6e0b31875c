// The fake V4L2 device: buffer queues, formats, streaming and faults. Controls live in
// fake_v4l2_controls.cpp, the fault parser and sources in fake_v4l2_source.cpp.
#include "capture/fake_v4l2.hpp"

#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "capture/fake_v4l2_impl.hpp"

namespace mother::capture {
namespace {

template <size_t N>
void copy_str(uint8_t (&dst)[N], const char* src) {
  std::memset(dst, 0, N);
  std::strncpy(reinterpret_cast<char*>(dst), src, N - 1);
}

int fail(int err) {
  errno = err;
  return -1;
}

const char* format_description(uint32_t fourcc) {
  if (fourcc == kFourccMJPG) return "Motion-JPEG";
  if (fourcc == kFourccYUYV) return "YUYV 4:2:2";
  if (fourcc == kFourccNV12) return "Y/UV 4:2:0";
  if (fourcc == kFourccGREY) return "8-bit Greyscale";
  if (fourcc == kFourccBGR3) return "24-bit BGR 8-8-8";
  return "unknown";
}

}  // namespace

FakeV4l2Device::FakeV4l2Device() : impl_(std::make_unique<Impl>()) {}
FakeV4l2Device::~FakeV4l2Device() = default;

Status FakeV4l2Device::create(std::unique_ptr<FakeFrameFeed> feed, const FakeStreamFormat& format,
                              const FakeV4l2Config& config, std::unique_ptr<FakeV4l2Device>* out) {
  std::string why;
  if (!config.check(&why)) return Status::Error(Status::kBadInput, config.device_path + ": " + why);
  if (format.width <= 0 || format.height <= 0 || format.fourcc == 0)
    return Status::Error(Status::kBadInput, config.device_path + ": no frame format");
  std::unique_ptr<FakeV4l2Device> dev(new FakeV4l2Device());
  Impl& d = *dev->impl_;
  d.config = config;
  d.format = format;
  if (d.format.stride <= 0) d.format.stride = default_stride(format.fourcc, format.width);
  if (d.format.fps <= 0) d.format.fps = 30;
  d.feed = std::move(feed);
  Status s = parse_fake_faults(config.faults, &d.faults);
  if (!s.ok()) return Status::Error(s.code, config.device_path + ": " + s.message);
  d.interval = fps_to_interval(d.format.fps);
  d.init_controls();
  *out = std::move(dev);
  return Status::Ok();
}

FakeV4l2Device::Counters FakeV4l2Device::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Counters c;
  c.open_fds = int(impl_->fds.size());
  c.buffers = int(impl_->bufs.size());
  for (const auto& b : impl_->bufs) c.mapped += b.maps;
  c.streaming = impl_->streaming;
  c.produced = impl_->produced;
  c.paced_drops = impl_->paced_drops;
  c.unplugs = impl_->unplugs;
  c.gone = impl_->gone;
  return c;
}

bool FakeV4l2Device::replug_pending() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->gone && impl_->replug;
}

bool FakeV4l2Device::node_present() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  const Impl& d = *impl_;
  return !d.gone || (d.replug && Impl::Clock::now() >= d.replug_at);
}

int64_t FakeV4l2Device::control_value(uint32_t id) const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  const auto* c = impl_->find_control(id);
  return c ? c->value : 0;
}

int FakeV4l2Device::open(const char* path, int flags) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Impl& d = *impl_;
  if (d.gone && d.replug && Impl::Clock::now() >= d.replug_at) d.come_back();
  if (d.gone || path == nullptr || d.config.device_path != path) return fail(ENOENT);
  for (const auto& f : d.faults)
    if (f.kind == FakeFault::Kind::kEbusy) return fail(EBUSY);
  int fd = d.config.first_fd + d.next_fd++;
  d.fds.insert(fd);
  return fd;
}

int FakeV4l2Device::close(int fd) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Impl& d = *impl_;
  if (!d.fds.erase(fd)) return fail(EBADF);
  if (d.owner_fd == fd) {  // like vb2's release: stop streaming, free what is not mapped
    d.stream_off();
    d.owner_fd = -1;
    d.free_buffers_if_unmapped();
  }
  return 0;
}

void* FakeV4l2Device::mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Impl& d = *impl_;
  if (!d.fds.count(fd)) return errno = EBADF, MAP_FAILED;
  if (!(flags & MAP_SHARED) || d.buf_len == 0 || offset < 0 || size_t(offset) % d.buf_len != 0)
    return errno = EINVAL, MAP_FAILED;
  size_t i = size_t(offset) / d.buf_len;
  if (i >= d.bufs.size() || length == 0 || length > d.buf_len) return errno = EINVAL, MAP_FAILED;
  ++d.bufs[i].maps;
  return d.bufs[i].mem.get();
}

int FakeV4l2Device::munmap(void* addr, size_t length) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Impl& d = *impl_;
  for (auto& b : d.bufs) {
    if (b.mem.get() == addr && b.maps > 0) {
      --b.maps;
      return 0;
    }
  }
  for (auto it = d.orphans.begin(); it != d.orphans.end(); ++it) {
    if (it->mem.get() == addr && it->maps > 0) {
      if (--it->maps == 0) d.orphans.erase(it);
      return 0;
    }
  }
  return fail(EINVAL);
}

int FakeV4l2Device::poll(pollfd* fds, nfds_t nfds, int timeout_ms) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::max(timeout_ms, 0));
  std::unique_lock<std::mutex> lock(impl_->mu);
  Impl& d = *impl_;
  for (;;) {
    int ready = 0;
    bool any_eintr = false;
    Clock::time_point wake = Clock::time_point::max();
    for (nfds_t i = 0; i < nfds; ++i) {
      pollfd& p = fds[i];
      p.revents = 0;
      if (!d.fds.count(p.fd)) {
        p.revents = POLLNVAL;
      } else if (d.gone) {
        p.revents = POLLERR | POLLHUP | POLLPRI;
      } else if (d.queue_error || !d.streaming || p.fd != d.owner_fd) {
        p.revents = POLLERR;
      } else if (d.done.empty() && d.take_fault(FakeFault::Kind::kEintr, d.next_dequeue_index())) {
        any_eintr = true;
      } else {
        d.advance(Clock::now());
        if (d.gone) {
          p.revents = POLLERR | POLLHUP | POLLPRI;
        } else if (d.queue_error) {
          p.revents = POLLERR;
        } else if (!d.done.empty() || d.last_dequeued) {
          p.revents = p.events & (POLLIN | POLLRDNORM);
        } else {
          if (d.config.paced && d.have_pending) wake = std::min(wake, d.due_time());
          if (Clock::now() < d.hold_until) wake = std::min(wake, d.hold_until);  // a stall ends
        }
      }
      if (p.revents) ++ready;
    }
    if (any_eintr) return fail(EINTR);
    if (ready) return ready;
    if (timeout_ms == 0) return 0;
    if (timeout_ms > 0 && Clock::now() >= deadline) return 0;
    auto until = timeout_ms < 0 ? wake : std::min(wake, deadline);
    if (until == Clock::time_point::max())
      d.cv.wait(lock);
    else
      d.cv.wait_until(lock, until);
  }
}

int FakeV4l2Device::ioctl(int fd, unsigned long request, void* arg) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Impl& d = *impl_;
  if (!d.fds.count(fd)) return fail(EBADF);
  if (d.gone) return fail(ENODEV);
  if (arg == nullptr) return fail(EFAULT);
  const uint32_t capture_type =
      d.config.capture_node ? uint32_t(V4L2_BUF_TYPE_VIDEO_CAPTURE) : 0xffffffffu;
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      std::memset(cap, 0, sizeof *cap);
      copy_str(cap->driver, "mother-fake");
      copy_str(cap->card, "mother fake V4L2");
      copy_str(cap->bus_info, "platform:mother-fake");
      cap->version = (6 << 16) | (1 << 8);
      cap->device_caps = (d.config.capture_node ? V4L2_CAP_VIDEO_CAPTURE : V4L2_CAP_META_CAPTURE) |
                         V4L2_CAP_STREAMING;
      cap->capabilities = cap->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* f = static_cast<v4l2_fmtdesc*>(arg);
      if (f->type != capture_type || f->index != 0) return fail(EINVAL);
      uint32_t index = f->index, type = f->type;
      std::memset(f, 0, sizeof *f);
      f->index = index;
      f->type = type;
      f->pixelformat = d.format.fourcc;
      f->flags = d.format.fourcc == kFourccMJPG ? V4L2_FMT_FLAG_COMPRESSED : 0;
      copy_str(f->description, format_description(d.format.fourcc));
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* f = static_cast<v4l2_frmsizeenum*>(arg);
      if (f->index != 0 || f->pixel_format != d.format.fourcc) return fail(EINVAL);
      f->type = V4L2_FRMSIZE_TYPE_DISCRETE;
      f->discrete.width = uint32_t(d.format.width);
      f->discrete.height = uint32_t(d.format.height);
      return 0;
    }
    case VIDIOC_ENUM_FRAMEINTERVALS: {
      auto* f = static_cast<v4l2_frmivalenum*>(arg);
      if (f->index != 0 || f->pixel_format != d.format.fourcc ||
          f->width != uint32_t(d.format.width) || f->height != uint32_t(d.format.height))
        return fail(EINVAL);
      f->type = V4L2_FRMIVAL_TYPE_DISCRETE;
      f->discrete = d.interval;
      return 0;
    }
    case VIDIOC_G_FMT:
    case VIDIOC_S_FMT:
    case VIDIOC_TRY_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != capture_type) return fail(EINVAL);
      if (request == VIDIOC_S_FMT && !d.bufs.empty()) return fail(EBUSY);
      // The driver's answer, whatever was asked: it has one format and one size.
      d.fill_format(f);
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      if (p->type != capture_type) return fail(EINVAL);
      std::memset(&p->parm, 0, sizeof p->parm);
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p->parm.capture.timeperframe = d.interval;
      return 0;
    }
    case VIDIOC_REQBUFS:
      return d.reqbufs(fd, static_cast<v4l2_requestbuffers*>(arg), capture_type);
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->type != capture_type || b->index >= d.bufs.size()) return fail(EINVAL);
      d.fill_buffer(b->index, b);
      return 0;
    }
    case VIDIOC_QBUF:
      return d.qbuf(fd, static_cast<v4l2_buffer*>(arg), capture_type);
    case VIDIOC_DQBUF:
      return d.dqbuf(fd, static_cast<v4l2_buffer*>(arg), capture_type);
    case VIDIOC_STREAMON:
    case VIDIOC_STREAMOFF: {
      if (*static_cast<int*>(arg) != int(capture_type)) return fail(EINVAL);
      if (d.owner_fd != -1 && d.owner_fd != fd) return fail(EBUSY);
      if (request == VIDIOC_STREAMOFF) {
        d.stream_off();
        d.cv.notify_all();
        return 0;
      }
      if (d.bufs.empty()) return fail(EINVAL);
      if (d.queue_error) return fail(EIO);
      if (!d.streaming) {
        d.streaming = true;
        d.stream_start = std::chrono::steady_clock::now();
        d.have_ts0 = false;
      }
      return 0;
    }
    case VIDIOC_QUERYCTRL:
      return d.queryctrl(static_cast<v4l2_queryctrl*>(arg));
    case VIDIOC_QUERYMENU:
      return d.querymenu(static_cast<v4l2_querymenu*>(arg));
    case VIDIOC_G_CTRL:
      return d.g_ctrl(static_cast<v4l2_control*>(arg));
    case VIDIOC_S_CTRL:
      return d.s_ctrl(static_cast<v4l2_control*>(arg));
    default:
      return fail(ENOTTY);
  }
}

// ---- Impl: buffers and streaming -------------------------------------------------------------

v4l2_fract fps_to_interval(double fps) {
  // In 100 ns units, like uvcvideo (1/30 s = 333333/10000000), reduced.
  uint32_t num = uint32_t(std::lround(1e7 / fps)), den = 10000000;
  uint32_t g = std::gcd(num, den);
  return {num / g, den / g};
}

void FakeV4l2Device::Impl::fill_format(v4l2_format* f) const {
  uint32_t type = f->type;
  std::memset(&f->fmt, 0, sizeof f->fmt);
  f->type = type;
  auto& p = f->fmt.pix;
  p.width = uint32_t(format.width);
  p.height = uint32_t(format.height);
  p.pixelformat = format.fourcc;
  p.field = V4L2_FIELD_NONE;
  p.bytesperline = uint32_t(format.fourcc == kFourccMJPG ? 0 : format.stride);
  p.sizeimage = uint32_t(sizeimage());
  p.colorspace = format.fourcc == kFourccMJPG ? V4L2_COLORSPACE_JPEG : V4L2_COLORSPACE_SRGB;
}

size_t FakeV4l2Device::Impl::sizeimage() const {
  size_t raw = image_bytes(format.fourcc, format.width, format.height, format.stride);
  if (raw > 0) return raw;
  // Compressed: what uvcvideo cameras announce is about w*h*2; leave room for odd payloads.
  return size_t(format.width) * format.height * 3 + 4096;
}

int FakeV4l2Device::Impl::reqbufs(int fd, v4l2_requestbuffers* r, uint32_t capture_type) {
  if (r->type != capture_type || r->memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
  if (owner_fd != -1 && owner_fd != fd) return fail(EBUSY);
  if (streaming) return fail(EBUSY);
  for (const auto& b : bufs)
    if (b.maps > 0) return fail(EBUSY);
  bufs.clear();
  queued.clear();
  done.clear();
  std::memset(r->reserved, 0, sizeof r->reserved);
  r->capabilities = V4L2_BUF_CAP_SUPPORTS_MMAP;
  if (r->count == 0) {
    owner_fd = -1;
    buf_len = 0;
    return 0;
  }
  uint32_t n =
      std::clamp<uint32_t>(r->count, uint32_t(config.min_buffers), uint32_t(config.max_buffers));
  const size_t page = 4096;
  buf_len = (sizeimage() + page - 1) / page * page;
  for (uint32_t i = 0; i < n; ++i) {
    Buf b;
    b.mem.reset(new uint8_t[buf_len]());
    bufs.push_back(std::move(b));
  }
  r->count = n;
  owner_fd = fd;
  return 0;
}

void FakeV4l2Device::Impl::free_buffers_if_unmapped() {
  for (auto& b : bufs)
    if (b.maps > 0) orphans.push_back(std::move(b));  // memory stays valid until munmap
  bufs.clear();
  queued.clear();
  done.clear();
  buf_len = 0;
}

void FakeV4l2Device::Impl::fill_buffer(uint32_t i, v4l2_buffer* b) const {
  const Buf& buf = bufs[i];
  if (buf.state == Buf::kDone || buf.state == Buf::kDequeued) {
    *b = buf.meta;
  } else {
    std::memset(b, 0, sizeof *b);
  }
  b->index = i;
  b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b->memory = V4L2_MEMORY_MMAP;
  b->length = uint32_t(buf_len);
  b->m.offset = uint32_t(i * buf_len);
  b->flags &= ~(V4L2_BUF_FLAG_MAPPED | V4L2_BUF_FLAG_QUEUED | V4L2_BUF_FLAG_DONE);
  // Like vb2: the queue's timestamp type is reported in every buffer, filled or not.
  b->flags |= V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  if (buf.maps > 0) b->flags |= V4L2_BUF_FLAG_MAPPED;
  if (buf.state == Buf::kQueued) b->flags |= V4L2_BUF_FLAG_QUEUED;
  if (buf.state == Buf::kDone) b->flags |= V4L2_BUF_FLAG_DONE;
}

int FakeV4l2Device::Impl::qbuf(int fd, v4l2_buffer* b, uint32_t capture_type) {
  if (b->type != capture_type || b->memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
  if (fd != owner_fd) return fail(EBUSY);
  if (b->index >= bufs.size()) return fail(EINVAL);
  if (queue_error) return fail(EIO);
  Buf& buf = bufs[b->index];
  if (buf.state != Buf::kDequeued) return fail(EINVAL);
  buf.state = Buf::kQueued;
  queued.push_back(b->index);
  fill_buffer(b->index, b);
  cv.notify_all();
  return 0;
}

int FakeV4l2Device::Impl::dqbuf(int fd, v4l2_buffer* b, uint32_t capture_type) {
  if (b->type != capture_type || b->memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
  if (fd != owner_fd) return fail(EBUSY);
  if (queue_error) return fail(EIO);
  if (!streaming) return fail(EINVAL);
  if (take_fault(FakeFault::Kind::kEagain, next_dequeue_index())) return fail(EAGAIN);
  if (done.empty()) {
    if (last_dequeued) return fail(EPIPE);
    advance(std::chrono::steady_clock::now());
    if (gone) return fail(ENODEV);
    if (queue_error) return fail(EIO);
    if (done.empty()) return fail(EAGAIN);
  }
  uint32_t i = done.front();
  done.pop_front();
  Buf& buf = bufs[i];
  buf.state = Buf::kDequeued;
  fill_buffer(i, b);
  if (buf.meta.flags & V4L2_BUF_FLAG_LAST) last_dequeued = true;
  return 0;
}

void FakeV4l2Device::Impl::stream_off() {
  streaming = false;
  for (auto& b : bufs) b.state = Buf::kDequeued;
  queued.clear();
  done.clear();
  last_dequeued = false;
  last_produced = false;  // a restarted stream at its end gets its LAST buffer again
}

}  // namespace mother::capture
