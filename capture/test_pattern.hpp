// capture/test_pattern.hpp — a synthetic camera (like the kernel's vivid driver, which we cannot
// load here): colour bars, a moving box and a frame counter, in MJPG, YUYV, NV12, GREY or BGR3.
//
//   SourceOptions opt;  opt.fourcc = kFourccMJPG; opt.width = 320; opt.height = 240; opt.fps = 25;
//   std::unique_ptr<FrameSource> src;
//   Status s = open_pattern_source("frames=50,drop=10:11", opt, &src);   // or "pattern:..." in
//   src->start();                                                        // open_source()
//
// ARGS: comma- (or '&'-) separated key=value, all optional:
//   frames=N        end the stream (kEnd) after N delivered frames (default: never)
//   drop=A:B:...    sequence numbers the "driver" drops: never delivered, so sequences jump
//   corrupt=A:B:... sequence numbers delivered with corrupt=true (MJPG payload cut in half)
// Format/size/fps come from the options (defaults MJPG, 640x480, 25 fps).
//
// Frames are deterministic: sequence i has timestamp 1000000 + round(i * 1e6 / fps) µs and the
// same bytes on every run (MJPEG through OpenCV's libjpeg at quality 85), and they come as fast
// as asked. With options.paced the source paces in real time and stamps frames with
// CLOCK_MONOTONIC (like V4L2), so bytes still repeat but timestamps do not.
//
// Pitfalls: unpaced, next() never waits, so a loop over it runs as fast as it can, and the
// timestamps are synthetic, not the host's clock (latency figures mean nothing then). Like every
// FrameSource, it is used from one thread at a time.
#pragma once

#include <memory>
#include <string>

#include "capture/source.hpp"

namespace mother::capture {

Status open_pattern_source(const std::string& args, const SourceOptions& options,
                           std::unique_ptr<FrameSource>* out);

}  // namespace mother::capture
