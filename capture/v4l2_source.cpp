#include "capture/v4l2_source.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>

#include "capture/v4l2_controls.hpp"

namespace mother::capture {
namespace {

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

std::string cstr(const uint8_t* s, size_t n) {
  return std::string(reinterpret_cast<const char*>(s),
                     strnlen(reinterpret_cast<const char*>(s), n));
}

// What the driver's timestamps are, from the flags vb2 reports in every buffer.
std::string timestamp_kind(uint32_t flags) {
  if ((flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) != V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC)
    return "CLOCK_MONOTONIC at dequeue (driver clock not monotonic)";
  if ((flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE)
    return "driver CLOCK_MONOTONIC, start of exposure";
  return "driver CLOCK_MONOTONIC, end of frame";
}

std::string describe_formats(const std::vector<FormatDescription>& formats) {
  std::string s;
  for (const auto& f : formats) {
    if (!s.empty()) s += "; ";
    s += fourcc_to_string(f.fourcc);
    for (const auto& z : f.sizes) {
      s += ' ';
      s += std::to_string(z.width);
      s += 'x';
      s += std::to_string(z.height);
    }
  }
  return s.empty() ? "(none listed)" : s;
}

class V4l2Source final : public FrameSource {
 public:
  V4l2Source(V4l2Sys* sys, std::string path, SourceOptions options)
      : sys_(sys), path_(std::move(path)), opt_(std::move(options)) {}
  ~V4l2Source() override { stop(); }

  Status open();
  Status start() override;
  Status next(Frame* frame, int timeout_ms) override;
  Status stop() override;
  const SourceInfo& info() const override { return info_; }
  SourceStats stats() const override { return stats_; }

 private:
  Status negotiate_format(const v4l2_capability& cap);
  void negotiate_fps();
  Status allocate_buffers();
  void release_buffers();
  Status finish(Status s) {
    ended_ = true;
    end_status_ = s;
    return s;
  }
  // Checks a dequeued buffer; empty string when it is good, else why it is skipped.
  const char* bad_buffer(const v4l2_buffer& b) const;

  V4l2Sys* sys_;
  std::string path_;
  SourceOptions opt_;
  V4l2Fd fd_;
  std::vector<V4l2Mapping> maps_;
  bool streaming_ = false;
  bool ended_ = false;
  Status end_status_;
  bool have_seq_ = false;
  uint64_t last_seq_ = 0;
  uint32_t sizeimage_ = 0;
  SourceInfo info_;
  SourceStats stats_;
};

Status V4l2Source::open() {
  info_.kind = "v4l2";
  info_.name = path_;
  if (opt_.buffer_count < 1 || opt_.buffer_count > 32)
    return Status::Error(
        Status::kBadInput,
        path_ + ": buffer_count " + std::to_string(opt_.buffer_count) + " is outside 1..32");
  fd_ = V4l2Fd(sys_, sys_->open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
  if (!fd_.valid()) {
    int err = errno;
    std::string ctx = path_ + ": open";
    if (err == EBUSY) ctx += " (the camera is in use by another program)";
    return Status::Errno(err, ctx);
  }
  v4l2_capability cap{};
  if (v4l2_xioctl(sys_, fd_.get(), VIDIOC_QUERYCAP, &cap) < 0) {
    int err = errno;
    return Status::Errno(err, path_ + ": VIDIOC_QUERYCAP (not a V4L2 device?)");
  }
  uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) {
    std::string why = (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE)
                          ? " is a multi-planar capture device, which is not supported"
                          : " is not a video capture node (a metadata or output node?)";
    return Status::Error(Status::kUnsupported, path_ + why);
  }
  if (!(caps & V4L2_CAP_STREAMING))
    return Status::Error(Status::kUnsupported,
                         path_ + " does not support streaming I/O (V4L2_CAP_STREAMING)");
  info_.description = cstr(cap.card, sizeof cap.card);
  info_.tags["device_card"] = info_.description;
  info_.tags["device_driver"] = cstr(cap.driver, sizeof cap.driver);
  info_.tags["device_bus"] = cstr(cap.bus_info, sizeof cap.bus_info);
  Status s = negotiate_format(cap);
  if (!s.ok()) return s;
  negotiate_fps();
  if (opt_.lock_exposure) {
    s = lock_v4l2_auto_controls(sys_, fd_.get(), path_);
    if (!s.ok()) return s;
  }
  s = apply_v4l2_controls(sys_, fd_.get(), path_, opt_.controls);
  if (!s.ok()) return s;
  std::vector<ControlDescription> ctrls;
  if (query_v4l2_controls(sys_, fd_.get(), path_, &ctrls).ok())
    for (const auto& c : ctrls)
      info_.tags["control_" + c.name] = std::to_string((long long)c.value);
  return allocate_buffers();
}

Status V4l2Source::negotiate_format(const v4l2_capability& cap) {
  std::vector<FormatDescription> formats;
  enum_v4l2_formats(sys_, fd_.get(), path_, &formats);  // best effort: only guides the choice
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (v4l2_xioctl(sys_, fd_.get(), VIDIOC_G_FMT, &fmt) < 0)
    return Status::Errno(errno, path_ + ": VIDIOC_G_FMT");
  V4l2FormatChoice current{fmt.fmt.pix.pixelformat, int(fmt.fmt.pix.width),
                           int(fmt.fmt.pix.height)};
  if (opt_.fourcc != 0 && !formats.empty() &&
      std::none_of(formats.begin(), formats.end(),
                   [&](const FormatDescription& f) { return f.fourcc == opt_.fourcc; }))
    return Status::Error(Status::kUnsupported, path_ + ": format " + fourcc_to_string(opt_.fourcc) +
                                                   " not offered; the device offers " +
                                                   describe_formats(formats));
  V4l2FormatChoice want = choose_v4l2_format(formats, current, opt_);
  fmt = {};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.pixelformat = want.fourcc;
  fmt.fmt.pix.width = uint32_t(want.width);
  fmt.fmt.pix.height = uint32_t(want.height);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (v4l2_xioctl(sys_, fd_.get(), VIDIOC_S_FMT, &fmt) < 0) {
    int err = errno;
    std::string ctx = path_ + ": VIDIOC_S_FMT " + fourcc_to_string(want.fourcc) + " " +
                      std::to_string(want.width) + "x" + std::to_string(want.height);
    if (err == EBUSY) ctx += " (the camera is in use by another program)";
    return Status::Errno(err, ctx);
  }
  if (opt_.fourcc != 0 && fmt.fmt.pix.pixelformat != opt_.fourcc)
    return Status::Error(Status::kUnsupported,
                         path_ + ": asked for " + fourcc_to_string(opt_.fourcc) +
                             ", the driver chose " + fourcc_to_string(fmt.fmt.pix.pixelformat) +
                             "; the device offers " + describe_formats(formats));
  info_.fourcc = fmt.fmt.pix.pixelformat;
  info_.width = int(fmt.fmt.pix.width);
  info_.height = int(fmt.fmt.pix.height);
  info_.stride = int(fmt.fmt.pix.bytesperline);
  if (info_.fourcc == kFourccMJPG) info_.stride = 0;  // compressed: no rows
  sizeimage_ = fmt.fmt.pix.sizeimage;
  (void)cap;
  return Status::Ok();
}

void V4l2Source::negotiate_fps() {
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  bool can_set = v4l2_xioctl(sys_, fd_.get(), VIDIOC_G_PARM, &parm) == 0 &&
                 (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME);
  if (opt_.fps > 0 && can_set) {
    // The frame interval as a fraction: 1000/(fps*1000), reduced.
    uint32_t num = 1000, den = uint32_t(std::lround(opt_.fps * 1000));
    uint32_t g = std::gcd(num, den);
    parm = {};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = num / g;
    parm.parm.capture.timeperframe.denominator = den / g;
    v4l2_xioctl(sys_, fd_.get(), VIDIOC_S_PARM, &parm);  // drivers round; G_PARM tells
  }
  parm = {};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (v4l2_xioctl(sys_, fd_.get(), VIDIOC_G_PARM, &parm) == 0 &&
      parm.parm.capture.timeperframe.numerator > 0)
    info_.fps = double(parm.parm.capture.timeperframe.denominator) /
                parm.parm.capture.timeperframe.numerator;
}

Status V4l2Source::allocate_buffers() {
  v4l2_requestbuffers req{};
  req.count = uint32_t(opt_.buffer_count);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (v4l2_xioctl(sys_, fd_.get(), VIDIOC_REQBUFS, &req) < 0) {
    int err = errno;
    std::string ctx = path_ + ": VIDIOC_REQBUFS " + std::to_string(opt_.buffer_count) + " MMAP";
    if (err == EBUSY) ctx += " (the camera is in use by another program)";
    return Status::Errno(err, ctx);
  }
  if (req.count < 1) return Status::Error(ENOMEM, path_ + ": VIDIOC_REQBUFS granted no buffers");
  info_.buffer_count = int(req.count);
  maps_.clear();
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (v4l2_xioctl(sys_, fd_.get(), VIDIOC_QUERYBUF, &b) < 0) {
      int err = errno;
      release_buffers();
      return Status::Errno(err, path_ + ": VIDIOC_QUERYBUF " + std::to_string(i));
    }
    void* p = sys_->mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.get(),
                         off_t(b.m.offset));
    if (p == MAP_FAILED) {
      int err = errno;
      release_buffers();
      return Status::Errno(err, path_ + ": mmap of buffer " + std::to_string(i));
    }
    maps_.emplace_back(sys_, p, b.length);
    if (i == 0) info_.tags["timestamps"] = timestamp_kind(b.flags);
  }
  return Status::Ok();
}

void V4l2Source::release_buffers() {
  maps_.clear();  // munmap first: drivers refuse to free mapped buffers (EBUSY)
  if (!fd_.valid()) return;
  v4l2_requestbuffers req{};
  req.count = 0;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  v4l2_xioctl(sys_, fd_.get(), VIDIOC_REQBUFS, &req);  // ENODEV after unplug: nothing to free
}

Status V4l2Source::start() {
  if (streaming_) return Status::Ok();
  if (!fd_.valid()) return Status::Error(EBADF, path_ + ": not open");
  if (maps_.empty()) {
    Status s = allocate_buffers();
    if (!s.ok()) return s;
  }
  for (size_t i = 0; i < maps_.size(); ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = uint32_t(i);
    if (v4l2_xioctl(sys_, fd_.get(), VIDIOC_QBUF, &b) < 0)
      return Status::Errno(errno, path_ + ": VIDIOC_QBUF " + std::to_string(i));
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (v4l2_xioctl(sys_, fd_.get(), VIDIOC_STREAMON, &type) < 0) {
    int err = errno;
    std::string ctx = path_ + ": VIDIOC_STREAMON";
    if (err == ENOSPC) ctx += " (USB bandwidth: try MJPG or a smaller size, or another port)";
    return Status::Errno(err, ctx);
  }
  streaming_ = true;
  ended_ = false;
  have_seq_ = false;
  return Status::Ok();
}

const char* V4l2Source::bad_buffer(const v4l2_buffer& b) const {
  if (b.flags & V4L2_BUF_FLAG_ERROR) return "flagged V4L2_BUF_FLAG_ERROR";
  if (b.bytesused == 0) return "empty";
  const uint8_t* p = maps_[b.index].data();
  size_t n = std::min<size_t>(b.bytesused, maps_[b.index].size());
  if (info_.fourcc == kFourccMJPG && !mjpeg_looks_complete(p, n)) return "truncated MJPEG";
  size_t need = image_bytes(info_.fourcc, info_.width, info_.height, info_.stride);
  if (need > 0 && n < need) return "short image";
  return nullptr;
}

Status V4l2Source::next(Frame* frame, int timeout_ms) {
  if (ended_) return end_status_;
  if (!streaming_) return Status::Error(EINVAL, path_ + ": next() before start()");
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::max(timeout_ms, 0));
  auto remaining_ms = [&]() -> int {
    if (timeout_ms < 0) return -1;
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    return int(std::max<int64_t>(left.count(), 0));
  };
  auto timed_out = [&] {
    return Status::Error(ETIMEDOUT,
                         path_ + ": no frame within " + std::to_string(timeout_ms) + " ms");
  };
  for (;;) {
    pollfd p{fd_.get(), POLLIN, 0};
    int r = sys_->poll(&p, 1, remaining_ms());
    if (r < 0) {
      int err = errno;
      if (err == EINTR || err == EAGAIN) {
        ++stats_.retries;
        if (timeout_ms >= 0 && remaining_ms() == 0) return timed_out();
        continue;
      }
      return finish(Status::Errno(err, path_ + ": poll"));
    }
    if (r == 0) return timed_out();
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (sys_->ioctl(fd_.get(), VIDIOC_DQBUF, &b) < 0) {
      int err = errno;
      if (err == EINTR || err == EAGAIN) {
        if (p.revents & POLLERR)  // nothing will come: poll and DQBUF disagree
          return finish(Status::Error(EIO, path_ + ": poll reports an error but VIDIOC_DQBUF "
                                                   "has no buffer (device stopped?)"));
        ++stats_.retries;
        if (timeout_ms >= 0 && remaining_ms() == 0) return timed_out();
        continue;
      }
      if (err == EPIPE) return finish(Status::End(path_ + ": end of stream"));
      std::string ctx = path_ + ": VIDIOC_DQBUF";
      if (err == ENODEV) ctx += " (camera unplugged?)";
      return finish(Status::Errno(err, ctx));
    }
    if (b.index >= maps_.size())
      return finish(Status::Error(EIO, path_ + ": driver returned buffer index " +
                                           std::to_string(b.index) + " of " +
                                           std::to_string(maps_.size())));
    const bool last = b.flags & V4L2_BUF_FLAG_LAST;
    if (last && b.bytesused == 0) return finish(Status::End(path_ + ": end of stream"));
    uint64_t seq = b.sequence;
    if (have_seq_ && seq > last_seq_ + 1) stats_.driver_dropped += seq - last_seq_ - 1;
    if (!have_seq_ || seq > last_seq_) last_seq_ = seq;
    have_seq_ = true;
    const char* bad = bad_buffer(b);
    if (!bad) {
      frame->sequence = seq;
      if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC)
        frame->timestamp_us = int64_t(b.timestamp.tv_sec) * 1000000 + b.timestamp.tv_usec;
      else
        frame->timestamp_us = monotonic_us();
      frame->fourcc = info_.fourcc;
      frame->width = info_.width;
      frame->height = info_.height;
      frame->stride = info_.stride;
      frame->corrupt = false;
      const uint8_t* src = maps_[b.index].data();
      frame->payload.assign(src, src + std::min<size_t>(b.bytesused, maps_[b.index].size()));
    } else {
      ++stats_.corrupt;
    }
    // Give the buffer back at once: the driver must never run out (stale frames, drops).
    if (!last && v4l2_xioctl(sys_, fd_.get(), VIDIOC_QBUF, &b) < 0) {
      int err = errno;
      return finish(Status::Errno(err, path_ + ": VIDIOC_QBUF " + std::to_string(b.index)));
    }
    if (last) finish(Status::End(path_ + ": end of stream"));
    if (bad) {
      if (last) return end_status_;
      continue;
    }
    ++stats_.delivered;
    return Status::Ok();
  }
}

Status V4l2Source::stop() {
  Status result;
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (v4l2_xioctl(sys_, fd_.get(), VIDIOC_STREAMOFF, &type) < 0 && errno != ENODEV)
      result = Status::Errno(errno, path_ + ": VIDIOC_STREAMOFF");
    streaming_ = false;
  }
  release_buffers();
  return result;
}

}  // namespace

bool mjpeg_looks_complete(const uint8_t* data, size_t size) {
  if (size < 4 || data[0] != 0xFF || data[1] != 0xD8) return false;
  size_t from = size > 1024 ? size - 1024 : 2;
  for (size_t i = size - 1; i > from; --i)
    if (data[i] == 0xD9 && data[i - 1] == 0xFF) return true;
  return false;
}

V4l2FormatChoice choose_v4l2_format(const std::vector<FormatDescription>& formats,
                                    const V4l2FormatChoice& current, const SourceOptions& o) {
  V4l2FormatChoice c;
  const FormatDescription* mjpg = nullptr;
  for (const auto& f : formats)
    if (f.fourcc == kFourccMJPG) mjpg = &f;
  c.fourcc = o.fourcc ? o.fourcc : (mjpg ? kFourccMJPG : current.fourcc);
  if (o.width > 0 && o.height > 0) {
    c.width = o.width;
    c.height = o.height;
    return c;
  }
  const FormatDescription* f = nullptr;
  for (const auto& x : formats)
    if (x.fourcc == c.fourcc) f = &x;
  const FrameSizeDescription* best = nullptr;
  const FrameSizeDescription* smallest = nullptr;
  if (f) {
    for (const auto& z : f->sizes) {
      long area = long(z.width) * z.height;
      if (z.width <= 1280 && z.height <= 720 && (!best || area > long(best->width) * best->height))
        best = &z;
      if (!smallest || area < long(smallest->width) * smallest->height) smallest = &z;
    }
  }
  if (!best) best = smallest;
  if (best) {
    c.width = best->width;
    c.height = best->height;
  } else {
    c.width = current.width;
    c.height = current.height;
  }
  return c;
}

Status open_v4l2_source(const std::string& device_path, const SourceOptions& options,
                        std::unique_ptr<FrameSource>* out, V4l2Sys* sys) {
  auto src = std::make_unique<V4l2Source>(sys ? sys : real_v4l2_sys(), device_path, options);
  Status s = src->open();
  if (!s.ok()) return s;
  *out = std::move(src);
  return Status::Ok();
}

}  // namespace mother::capture
