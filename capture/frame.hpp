// capture/frame.hpp — one camera frame as the driver delivered it, plus its pixel formats.
//
// A Frame keeps the camera's own payload (MJPEG stays compressed, YUYV stays packed) so that
// recordings are bit-exact and decoding happens once, where it is needed (decode.hpp).
//
//   Frame f;
//   if (source->next(&f, 1000).ok()) use(f.sequence, f.timestamp_us, f.payload);
//
// Pitfalls: `timestamp_us` is the driver's clock (CLOCK_MONOTONIC for V4L2, CLOCK_BOOTTIME for
// libcamera, the recorded pts for replays): compare it only with timestamps of the same source.
// A gap in `sequence` means the driver dropped frames. `corrupt` frames carry whatever bytes
// arrived; decoders refuse them.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mother::capture {

constexpr uint32_t make_fourcc(char a, char b, char c, char d) {
  return uint32_t(uint8_t(a)) | uint32_t(uint8_t(b)) << 8 | uint32_t(uint8_t(c)) << 16 |
         uint32_t(uint8_t(d)) << 24;
}
inline constexpr uint32_t kFourccMJPG = make_fourcc('M', 'J', 'P', 'G');
inline constexpr uint32_t kFourccYUYV = make_fourcc('Y', 'U', 'Y', 'V');
inline constexpr uint32_t kFourccNV12 = make_fourcc('N', 'V', '1', '2');
inline constexpr uint32_t kFourccBGR3 = make_fourcc('B', 'G', 'R', '3');  // packed 24-bit BGR
inline constexpr uint32_t kFourccGREY = make_fourcc('G', 'R', 'E', 'Y');

// "MJPG" for kFourccMJPG; non-printable bytes as '?'.
std::string fourcc_to_string(uint32_t fourcc);
// Parses "MJPG", "YUYV", "NV12", "BGR3", "GREY" (case-insensitive); returns 0 when unknown.
uint32_t fourcc_from_string(const std::string& s);
// Bytes of an uncompressed image of this format (0 for compressed formats or unknown).
size_t image_bytes(uint32_t fourcc, int width, int height, int stride);
// Default stride in bytes of row 0 for packed/planar formats (0 for compressed ones).
int default_stride(uint32_t fourcc, int width);

struct Frame {
  uint64_t sequence = 0;     // driver frame counter; gaps are driver drops
  int64_t timestamp_us = 0;  // driver timestamp, µs (see pitfalls above)
  uint32_t fourcc = 0;       // pixel format of payload
  int width = 0;             // pixels
  int height = 0;            // pixels
  int stride = 0;            // bytes per row of plane 0; 0 for compressed formats
  bool corrupt = false;      // driver flagged an error, or the payload is truncated
  std::vector<uint8_t> payload;
};

}  // namespace mother::capture
