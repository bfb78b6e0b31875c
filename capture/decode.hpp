// capture/decode.hpp — camera payloads to OpenCV images (BGR or gray).
//
//   cv::Mat bgr;
//   Decoder dec;                       // no state of its own: the output Mat is what to reuse
//   Status s = dec.to_bgr(frame, &bgr);
//
// Supported: MJPG (libjpeg via OpenCV), YUYV, NV12, BGR3, GREY. Grey is full range (0..255) in
// every format: YUYV's and NV12's limited-range luma (16..235, BT.601) is expanded, as to_bgr's
// conversions do and JPEG's luma already is. Pitfalls: corrupt frames and
// truncated JPEGs give kBadInput, never a half-decoded image; the output Mat is reallocated only
// when the size changes, so hold on to it between frames.
// Threads: any thread; a Decoder keeps no state, the output Mat is the caller's.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "capture/frame.hpp"
#include "base/status.hpp"

namespace mother::capture {

using base::Status;  // the one error type of every room (base/status.hpp)

class Decoder {
 public:
  Status to_bgr(const Frame& frame, cv::Mat* bgr);
  Status to_gray(const Frame& frame, cv::Mat* gray);
};

}  // namespace mother::capture
