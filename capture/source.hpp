// capture/source.hpp — where frames come from: a camera (V4L2, libcamera), a recording, or the
// fake V4L2 device that replays a recording through the real V4L2 code.
//
//   SourceOptions opt;                       // defaults: what the device prefers
//   opt.fourcc = kFourccMJPG; opt.width = 640; opt.height = 480; opt.fps = 25;
//   std::string why;
//   if (!opt.check(&why)) die(why);
//   std::unique_ptr<FrameSource> src;
//   Status s = open_source("v4l2:/dev/video0", opt, &src);   // or "file:rec.mkv", "fake:rec.mkv"
//   s = src->start();
//   Frame f;
//   while ((s = src->next(&f, 1000)).ok() || s.is_timeout()) { ... }
//   // s.is_end(): stream finished; otherwise s.message says why it stopped.
//   src->stop();
//
// Pitfalls: info() is only meaningful after open_source() succeeded; it reports what the driver
// *chose*, which may differ from what was asked. next() may return ETIMEDOUT any number of times.
// A source is used from one thread at a time (the capture thread).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "capture/frame.hpp"
#include "base/status.hpp"

namespace mother::capture {

using base::Status;  // the one error type of every room (base/status.hpp)

struct SourceOptions {
  uint32_t fourcc = 0;       // requested pixel format; 0 = device default (MJPG preferred)
  int width = 0;             // requested size in pixels; 0 = device default
  int height = 0;
  double fps = 0;            // requested frame rate; 0 = device default. Drivers round it.
  int buffer_count = 3;      // V4L2/libcamera buffers in flight, 2..32: fewer = lower latency,
                             // more = fewer drops when the consumer stalls
  bool lock_exposure = false;  // switch auto exposure / white balance / focus off, keep values
  std::map<std::string, int64_t> controls;  // control name (lower-case, '_' for spaces) → value
  bool paced = false;        // replays: deliver frames at the recorded timestamps (else ASAP)
  bool loop = false;         // replays: restart at the end instead of ending the stream
  std::string faults;        // fake device: fault script, see capture/fake_v4l2.hpp

  bool check(std::string* why) const;
};

struct SourceInfo {
  std::string kind;          // "v4l2", "libcamera", "file", "fake"
  std::string name;          // device path / camera id / file path
  std::string description;   // driver card name, camera model, container format
  uint32_t fourcc = 0;       // negotiated format
  int width = 0, height = 0, stride = 0;
  double fps = 0;            // negotiated (devices) or mean recorded (files) frame rate
  int buffer_count = 0;      // buffers the driver granted
  std::map<std::string, std::string> tags;  // controls, device info; written into recordings
};

// Counters a source keeps about what it could not deliver.
struct SourceStats {
  uint64_t delivered = 0;       // frames returned by next()
  uint64_t driver_dropped = 0;  // frames missing from the sequence numbering
  uint64_t corrupt = 0;         // frames flagged or found corrupt (skipped or delivered flagged)
  uint64_t retries = 0;         // EINTR/EAGAIN retried
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual Status start() = 0;
  // Waits up to timeout_ms for the next frame. Returns Ok with *frame filled, ETIMEDOUT, kEnd, or
  // an error (device gone, file damaged); after kEnd or an error the stream is over.
  virtual Status next(Frame* frame, int timeout_ms) = 0;
  virtual Status stop() = 0;
  virtual const SourceInfo& info() const = 0;
  virtual SourceStats stats() const = 0;
};

// Opens a source from a spec: "/dev/videoN", "v4l2:/dev/videoN", "libcamera:ID" (ID as listed by
// `mother devices`, or an index), "file:PATH" (a recording or any video FFmpeg reads), "fake:PATH"
// or "fake:PATH?faults=SCRIPT" (a recording played through the fake V4L2 device; the faults in
// the spec are added to options.faults). A bare path to an existing regular file means file:.
Status open_source(const std::string& spec, const SourceOptions& options,
                   std::unique_ptr<FrameSource>* out);

}  // namespace mother::capture
