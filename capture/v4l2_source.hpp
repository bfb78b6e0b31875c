// capture/v4l2_source.hpp — frames from a V4L2 capture device (uvcvideo webcams and the like),
// through the syscall seam of capture/v4l2_sys.hpp, so the fake device can stand in for one.
//
//   std::unique_ptr<FrameSource> src;
//   SourceOptions opt;                              // 0 = device default (MJPG ≤ 1280x720)
//   Status s = open_v4l2_source("/dev/video0", opt, &src);     // negotiates, maps buffers
//   if (!s.ok()) { std::cerr << s.message << "\n"; return s.exit_code(); }
//   s = src->start();                                          // QBUF all + STREAMON
//   Frame f;
//   while ((s = src->next(&f, 1000)).ok() || s.is_timeout()) { ... }
//   src->stop();                                               // STREAMOFF, munmap, REQBUFS 0
//
// What it does: QUERYCAP (needs VIDEO_CAPTURE + STREAMING), S_FMT (the driver may pick another
// size: info() tells), S_PARM after S_FMT and read back with G_PARM, controls (lock_exposure,
// then options.controls), REQBUFS MMAP (the driver may grant another count: info().buffer_count),
// QUERYBUF + mmap, and in next(): poll + DQBUF, copy of bytesused bytes, immediate QBUF (so the
// driver always has buffers: low latency, frames are never stale).
//
// Bad buffers are skipped and counted in stats().corrupt: V4L2_BUF_FLAG_ERROR, bytesused == 0,
// MJPEG without SOI at the start or EOI near the end (uvcvideo delivers a truncated first frame),
// uncompressed frames shorter than an image. Sequence gaps count as stats().driver_dropped.
// EINTR/EAGAIN are retried (stats().retries). ENODEV/EIO end the stream with an error naming the
// device. V4L2_BUF_FLAG_LAST or EPIPE from DQBUF end it with kEnd (the fake device at the end of
// its recording; memory-to-memory devices when drained).
//
// Timestamps: the driver's when it flags them CLOCK_MONOTONIC (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC),
// else CLOCK_MONOTONIC at dequeue; info().tags["timestamps"] says which.
//
// Pitfalls: an explicit options.fourcc the device cannot deliver is kUnsupported (drivers
// silently substitute another format; we do not pass that on). Sizes are snapped by the driver and
// accepted. Multi-planar devices are not supported. Opening a busy camera may fail late (EBUSY at
// S_FMT or REQBUFS, not at open).
// Threads: a FrameSource, used from one thread at a time (the capture thread): see source.hpp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "capture/devices.hpp"
#include "capture/source.hpp"
#include "base/status.hpp"
#include "capture/v4l2_sys.hpp"

namespace mother::capture {

using base::Status;  // the one error type of every room (base/status.hpp)

// sys == nullptr: the real operating system.
Status open_v4l2_source(const std::string& device_path, const SourceOptions& options,
                        std::unique_ptr<FrameSource>* out, V4l2Sys* sys = nullptr);

// Like list_v4l2_devices() (capture/devices.hpp, which scans "/dev" with the real OS) but over any
// directory and sys: every entry named videoN, sorted by N. Nodes without VIDEO_CAPTURE in their
// device caps (uvcvideo metadata nodes) are skipped; nodes that cannot be opened or queried are
// listed with `error`. A missing directory or no nodes: Ok, nothing appended.
Status list_v4l2_devices(const std::string& dev_dir, V4l2Sys* sys,
                         std::vector<DeviceDescription>* out);

// ENUM_FMT + ENUM_FRAMESIZES + ENUM_FRAMEINTERVALS of an open device. Stepwise/continuous sizes
// are listed as their minimum and maximum plus 640x480 and 1280x720 when inside the range;
// stepwise intervals as their min and max rate.
Status enum_v4l2_formats(V4l2Sys* sys, int fd, const std::string& device,
                         std::vector<FormatDescription>* out);

struct V4l2FormatChoice {
  uint32_t fourcc = 0;
  int width = 0, height = 0;
};
// What to ask S_FMT for. Requested values win; for the rest: MJPG if offered (else the current
// format), at the largest offered size within 1280x720 (the smallest offered one if none fits;
// the current size when the device lists no sizes).
V4l2FormatChoice choose_v4l2_format(const std::vector<FormatDescription>& formats,
                                    const V4l2FormatChoice& current, const SourceOptions& options);

// True when an MJPEG payload starts with SOI (FF D8) and has EOI (FF D9) in its last 1 KiB
// (cameras pad after EOI); false for truncated frames.
bool mjpeg_looks_complete(const uint8_t* data, size_t size);

}  // namespace mother::capture
