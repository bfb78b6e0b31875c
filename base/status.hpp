// base/status.hpp — the one error type of every room: errno-style codes with context.
//
// Every call that can fail (a device, a file, a fit) returns a Status. `code` is an errno value
// (EINVAL, ENODEV, EBUSY, ...) or one of the codes below; `message` names the input (device path,
// file, frame index) and says what went wrong, ready to print to a user.
//
//   base::Status s = source->start();
//   if (!s.ok()) { std::cerr << s.message << "\n"; return s.exit_code(); }
//
// Threads: a value type; exceptions never cross threads, a Status does (copy it).
// Why errno codes: the capture layer's failures are the kernel's (ENODEV when a camera is
// unplugged, EBUSY when another program holds it), and the CLI maps them to exit codes 2/1.
// Pitfalls: ETIMEDOUT from FrameSource::next() is not a failure, it means "no frame yet"; kEnd
// means the stream ended normally (end of a recording). Check `is_timeout()` / `is_end()` first.
#pragma once

#include <cerrno>
#include <string>

namespace mother::base {

struct Status {
  // mother's own codes, negative so they never collide with errno values.
  static constexpr int kEnd = -1;          // end of stream (recording finished, device stopped)
  static constexpr int kBadInput = -2;     // input data is malformed (corrupt file, bad spec)
  static constexpr int kUnsupported = -3;  // the request cannot be met (format, backend missing)

  int code = 0;         // 0 on success, errno or one of the codes above
  std::string message;  // human-readable, names the input; empty on success

  bool ok() const { return code == 0; }
  bool is_timeout() const { return code == ETIMEDOUT; }
  bool is_end() const { return code == kEnd; }

  // Exit status for the `mother` program: 2 for bad input/arguments/missing devices, 1 otherwise.
  int exit_code() const;

  static Status Ok() { return {}; }
  // "context: strerror(err)", e.g. Errno(ENODEV, "/dev/video3: VIDIOC_DQBUF").
  static Status Errno(int err, const std::string& context);
  static Status Error(int code, std::string message) { return {code, std::move(message)}; }
  static Status End(std::string message = "end of stream") { return {kEnd, std::move(message)}; }
};

}  // namespace mother::base
