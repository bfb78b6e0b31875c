// render/video_writer.hpp — writes BGR frames at a fixed rate to a video file (.mp4 by default),
// with an optional mono 16-bit PCM audio track encoded as AAC: for `mother say` (the talking
// head with its voice), `mother view --video` and reports.
//
//   render::VideoOptions opt;
//   opt.fps = 25;
//   opt.audio_sample_rate = 22050;          // 0: no audio track
//   render::VideoWriter w;
//   base::Status s = w.open("say.mp4", 640, 480, opt);
//   s = w.write_audio(pcm.data(), pcm.size());   // any time before close(), in pieces or at once
//   for (const cv::Mat& f : frames) s = w.write(f);   // CV_8UC3, 640×480, frame i at i/fps s
//   s = w.close();                                   // flushes the encoders, writes the index
//
// Codec: H.264 (libx264, yuv420p, CRF `quality`) when FFmpeg has the encoder, else MPEG-4 Part 2
// (FFmpeg's own `mpeg4`, qscale from `quality`): codec_name() says which. The container is
// chosen from the file name's extension (.mp4, .mkv, .mov, .avi…).
// Audio is buffered and interleaved with the video as the video advances; at close() whatever
// audio remains is written even when it outlasts the video (the file's duration is then the
// audio's).
//
// Pitfalls: width and height must be even (4:2:0 chroma); frames of another size or type are
// refused with an error naming the file and the frame. Errors are sticky: after a failed write
// every later call repeats it. The destructor closes the file but drops close()'s Status: call
// close() yourself to know that the file is complete.
// Threads: a VideoWriter is used by one thread at a time.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "base/status.hpp"

namespace mother::render {

struct VideoOptions {
  double fps = 25;             // frames per second (0, 240]; frame i is shown at i/fps s
  int quality = 20;            // H.264 CRF 0–51 (lower = better, bigger; 18–23 is typical);
                               // for MPEG-4 mapped to qscale 2–31
  std::string codec = "auto";  // "auto" (H.264 if available, else MPEG-4), "h264", "mpeg4"
  int audio_sample_rate = 0;   // Hz of the mono PCM given to write_audio(); 0: no audio track
  int audio_bitrate = 96000;   // AAC bits per second (16000–320000)
  int threads = 2;             // encoder threads (0: FFmpeg decides); the machine is shared
  bool check(std::string* why) const;
};

class VideoWriter {
 public:
  VideoWriter();
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  base::Status open(const std::string& path, int width, int height, const VideoOptions& options);
  // Appends one CV_8UC3 BGR frame of the size given to open().
  base::Status write(const cv::Mat& bgr);
  // Appends mono samples (only when opened with audio_sample_rate > 0).
  base::Status write_audio(const int16_t* samples, size_t count);
  // Flushes and finishes the file (idempotent; also called by the destructor).
  base::Status close();

  bool is_open() const;
  int64_t frames_written() const;
  int64_t audio_samples_written() const;  // samples given to write_audio()
  const std::string& codec_name() const;  // "libx264" or "mpeg4" once open

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mother::render
