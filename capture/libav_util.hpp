// capture/libav_util.hpp — RAII for FFmpeg handles, error strings, and capture of FFmpeg's log.
//
// FFmpeg reports some damage only through its log (a Matroska demuxer that meets garbage logs
// "Invalid EBML number" and silently resyncs to the next cluster). LogCapture collects those
// messages for the calls made inside its scope on this thread, so a reader can turn them into a
// Status naming the file and the frame instead of letting them scroll past on stderr:
//
//   InputPtr in = ...;
//   LogCapture log;                        // this thread, until destroyed
//   int r = av_read_frame(in.get(), pkt.get());
//   if (!log.first_error().empty()) ...    // the demuxer met damage, even if r >= 0
//
// Pitfalls: the log callback is process-wide (installed once, on first use); messages of other
// threads and outside any LogCapture go to FFmpeg's default callback unchanged. Messages below
// error level inside a capture are dropped (the Status says what matters).
#pragma once

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

#include <cstdarg>
#include <cstdint>
#include <memory>
#include <string>

namespace mother::capture::libav {

struct InputCloser {
  void operator()(AVFormatContext* c) const { avformat_close_input(&c); }
};
using InputPtr = std::unique_ptr<AVFormatContext, InputCloser>;

// Output contexts: freeing does not close the AVIOContext (see RecordingWriter::close).
struct OutputFreer {
  void operator()(AVFormatContext* c) const { avformat_free_context(c); }
};
using OutputPtr = std::unique_ptr<AVFormatContext, OutputFreer>;

struct PacketFreer {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
using PacketPtr = std::unique_ptr<AVPacket, PacketFreer>;

struct FrameFreer {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
using FramePtr = std::unique_ptr<AVFrame, FrameFreer>;

struct CodecFreer {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
using CodecPtr = std::unique_ptr<AVCodecContext, CodecFreer>;

struct SwsFreer {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
using SwsPtr = std::unique_ptr<SwsContext, SwsFreer>;

// av_strerror() as a std::string.
std::string error_string(int averror);

// CRC-32 (IEEE, as zlib's crc32()) of a buffer.
uint32_t crc32(const uint8_t* data, size_t size);

// Where the Matroska Segment of the file ends according to its header (EBML header + Segment
// size), or -1 when the size is unknown (a file whose writer was killed: the muxer patches it
// in at the end) or the file is not Matroska. A finished file shorter than this is truncated.
int64_t matroska_segment_end(const std::string& path);

// Collects FFmpeg log messages of error level or worse emitted on this thread while alive.
// Nestable: the innermost capture receives the messages.
class LogCapture {
 public:
  LogCapture();
  ~LogCapture();
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;

  // First error message seen (without trailing newline), or empty.
  const std::string& first_error() const { return first_error_; }
  int error_count() const { return errors_; }
  void clear() {
    first_error_.clear();
    errors_ = 0;
  }

 private:
  friend void log_callback(void*, int, const char*, va_list);
  LogCapture* outer_;
  std::string first_error_;
  int errors_ = 0;
};

}  // namespace mother::capture::libav
