// capture/video_file.hpp — any video file libavformat reads (mp4, avi, mpg, mov, webm, gif,
// H.264, MPEG-4, VP9, ...) as a FrameSource of decoded BGR3 frames.
//
// What: open_source("file:clip.mp4") lands here when the file is not one of mother's own
// recordings and its video is compressed by something other than MJPEG (recordings, MJPEG and
// raw video keep going through the bit-exact RecordingReader replay, unchanged). Each frame is
// decoded once, converted to packed BGR (fourcc BGR3, stride = 3 × width) and delivered with:
//   sequence      0, 1, 2, ... in display order (files drop nothing);
//   timestamp_us  the frame's presentation time in µs from the stream's start time (the time a
//                 player shows), from the decoder's best-effort pts; a frame without one (the
//                 last frames an MPEG decoder flushes have none) or whose time does not
//                 increase gets the previous one + one frame interval (its packet duration, else
//                 1 / the stream's frame rate).
//
//   SourceOptions opt; opt.paced = true;          // paced/loop as for recordings
//   std::unique_ptr<FrameSource> src;
//   Status s = open_video_file_source("talk.mp4", opt, &src);
//   s = src->start();
//   Frame f;
//   while ((s = src->next(&f, 1000)).ok() || s.is_timeout()) decoder.to_bgr(f, &bgr);
//
// Why BGR3: capture::Decoder already accepts it (to_bgr is a copy, to_gray one cvtColor), so
// the tracker, the landmarks and every command take these frames unchanged; it is lossless
// after the codec's own loss (re-encoding to MJPEG would add a second loss and about one decode
// more of CPU, ~0.7 ms per 640×480 frame), and keeps the chroma that YUYV would halve again. The
// price is memory: 0.9 MB per 640×480 frame in flight, which only matters to a caller that keeps
// many frames.
//
// Pitfalls: a frame whose size differs from the first one's (rare: resolution switches
// in adaptive streams) is rescaled to the first size, so info() stays true. Decoding errors in the
// middle of a file skip the damaged packet (counted in stats().corrupt) rather than end the
// stream, as players do; frames the decoder flags corrupt are delivered with `corrupt` set (the
// Decoder refuses them). The decoder runs on the calling thread, single-threaded.
// Threads: one thread at a time (the capture thread), as every FrameSource.
#pragma once

#include <memory>
#include <string>

#include "base/status.hpp"
#include "capture/source.hpp"

namespace mother::capture {

// True when `path` opens as a video file whose best video stream must be decoded (neither MJPEG
// nor raw video, and not a mother recording): the files open_video_file_source() is for. False
// for recordings, MJPEG/raw files, and anything FFmpeg cannot open (RecordingReader then
// reports why, as before).
bool is_decoded_video_file(const std::string& path);

// Opens `path` (see the top of this file). Errors name the file: ENOENT/EACCES, kBadInput when
// it is no video FFmpeg reads or has no video stream, kUnsupported when no decoder exists.
Status open_video_file_source(const std::string& path, const SourceOptions& options,
                              std::unique_ptr<FrameSource>* out);

}  // namespace mother::capture
