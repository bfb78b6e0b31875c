// capture/recording.hpp — Matroska recordings of camera frames (libavformat), bit-exact.
//
// A recording keeps the camera's own payload (MJPEG as V_MJPEG; YUYV, NV12, GREY, BGR3 as
// rawvideo yuyv422/nv12/gray/bgr24 in V_MS/VFW/FOURCC), and for each frame a "frame record"
// (a Matroska BlockAdditional in the same block) with its exact driver timestamp in µs, its
// sequence number, corrupt flag and a CRC-32 of the payload, so a replay is the capture again
// and damage is detected, not replayed. The block timestamps themselves are the same times
// rounded to ms (FFmpeg 5.1's muxer always writes a 1 ms TimestampScale) for players. Stream info
// (device, format, controls) goes into file tags (mother_*). ffprobe and players open the files.
//
//   RecordingWriter w;
//   Status s = w.open("rec.mkv", source->info());
//   while (...) s = w.write(frame);
//   s = w.close();          // also done by the destructor; a killed process still leaves a
//                           // readable file up to the last flushed cluster
//
//   RecordingReader r;
//   s = r.open("rec.mkv");  // any video file FFmpeg reads; non-recordings get synthetic sequences
//   Frame f;
//   while ((s = r.read(&f)).ok()) ...;   // s.is_end() at the end; else the damage, with frame
//   index
//
// Pitfalls: write() refuses frames whose format, size or stride differs from open()'s info.
// Timestamps must increase; a non-increasing one is written as previous+1 µs and counted (see
// stats()). Tag names come back lower-case (Matroska stores them upper-case). Damage (a cut,
// garbage, a skipped block) ends reading with kBadInput "FILE: frame N: ..."; the frames before
// it were returned intact. Files not written by RecordingWriter: sequence = frame index,
// timestamp = pts; codecs other than MJPEG and raw are decoded to BGR3 frames.
// Threads: a RecordingWriter or RecordingReader is used by one thread at a time.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "capture/frame.hpp"
#include "capture/source.hpp"
#include "base/status.hpp"

namespace mother::capture {

using base::Status;  // the one error type of every room (base/status.hpp)

struct RecordingSummary {
  std::string name;         // recorded device (SourceInfo::name), or the file's title
  std::string description;  // recorded device's description, or the container's name
  uint64_t frames = 0;
  uint32_t fourcc = 0;
  int width = 0, height = 0;
  double duration_s = 0;  // last pts − first pts + one mean frame interval
  double mean_fps = 0;
  uint64_t gaps = 0;     // sequence gaps (number of places where sequence jumped by > 1)
  uint64_t missing = 0;  // frames missing in those gaps
  uint64_t corrupt = 0;  // frames flagged corrupt
  std::map<std::string, std::string> tags;
};

// How a RecordingWriter writes. Defaults suit live capture.
struct RecordingOptions {
  // Frames per Matroska cluster; each full cluster is written and flushed to the kernel, so a
  // killed process loses at most this many frames. 1..1000: 1 costs ~40 bytes and one write()
  // per frame, larger values save a little space.
  int flush_every = 1;
  // Deterministic bytes (no random segment/track UIDs, no library version string): for
  // fixtures and tests. Off by default because UIDs identify a recording.
  bool bitexact = false;

  bool check(std::string* why) const;
};

struct RecordingStats {
  uint64_t frames = 0;               // frames written
  uint64_t bytes = 0;                // payload bytes written
  uint64_t timestamps_adjusted = 0;  // non-increasing timestamps rewritten as previous + 1 µs
};

class RecordingWriter {
 public:
  RecordingWriter();
  ~RecordingWriter();  // closes (finalises) the file if still open
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Creates `path` for frames of info.fourcc/width/height; info.tags and info.name/description
  // are stored as file tags.
  Status open(const std::string& path, const SourceInfo& info);
  Status open(const std::string& path, const SourceInfo& info, const RecordingOptions& options);
  Status write(const Frame& frame);
  // Writes the trailer (cues, duration). Safe to call twice.
  Status close();
  bool is_open() const;
  uint64_t frames_written() const;
  RecordingStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class RecordingReader {
 public:
  RecordingReader();
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  Status open(const std::string& path);
  // Next frame in file order. Ok, kEnd, or kBadInput naming the file and the frame index.
  Status read(Frame* frame);
  // Back to the first frame.
  Status rewind();
  // Stream info from the file (fourcc, size, mean fps, tags).
  const SourceInfo& info() const;
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads the whole file once and summarises it (for `mother info`). On damage, returns the error
// and fills *summary with what was read before it.
Status summarize_recording(const std::string& path, RecordingSummary* summary);

// A FrameSource over a RecordingReader: as fast as possible, or paced by the recorded
// timestamps (options.paced), optionally looping (options.loop; sequences and timestamps keep
// increasing across loops).
Status open_replay_source(const std::string& path, const SourceOptions& options,
                          std::unique_ptr<FrameSource>* out);

}  // namespace mother::capture
