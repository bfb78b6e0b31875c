// RecordingWriter and RecordingReader: Matroska through libavformat (FFmpeg 5.1).
//
// Layout of a recording (what FFmpeg 5.1's muxer can do, verified by the tests):
//  - one video track: MJPEG as V_MJPEG; raw formats as V_MS/VFW/FOURCC rawvideo (YUY2, NV12,
//    Y800, BGR\x18), which needs the muxer's allow_raw_vfw option;
//  - Matroska's block timestamps are in ms (the muxer forces TimestampScale 1 ms), so the exact
//    µs timestamp travels with each frame in a BlockAdditional (BlockAddID 1) "frame record":
//      "mother n=17 seq=19 ts=1680000 corrupt=0 crc=1a2b3c4d"
//    n is the writer's frame counter (a skipped block shows up as a jump), crc the CRC-32 of the
//    payload (Matroska blocks carry no checksum the demuxer verifies);
//  - file tags: mother_recording=1, mother_kind/name/description/fourcc/width/height/stride/fps,
//    and mother_tag_<key> for each SourceInfo::tags entry (Matroska upper-cases tag names, the
//    reader lower-cases them again);
//  - one cluster per `flush_every` frames, each written out at once, so a killed writer leaves a
//    file that reads up to its last cluster.
#include "capture/recording.hpp"

extern "C" {
#include <libavutil/intreadwrite.h>
#include <libavutil/pixdesc.h>
}

#include <sys/stat.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "capture/libav_util.hpp"

namespace mother::capture {

using libav::error_string;
using libav::LogCapture;

namespace {

constexpr AVRational kMicros = {1, 1000000};
constexpr const char* kTagPrefix = "mother_tag_";

AVPixelFormat pix_fmt_of(uint32_t fourcc) {
  if (fourcc == kFourccYUYV) return AV_PIX_FMT_YUYV422;
  if (fourcc == kFourccNV12) return AV_PIX_FMT_NV12;
  if (fourcc == kFourccGREY) return AV_PIX_FMT_GRAY8;
  if (fourcc == kFourccBGR3) return AV_PIX_FMT_BGR24;
  return AV_PIX_FMT_NONE;
}

uint32_t fourcc_of(AVPixelFormat f) {
  for (uint32_t c : {kFourccYUYV, kFourccNV12, kFourccGREY, kFourccBGR3})
    if (pix_fmt_of(c) == f) return c;
  return 0;
}

uint32_t payload_crc(const std::vector<uint8_t>& p) { return libav::crc32(p.data(), p.size()); }

// Status for an AVERROR from file I/O: errno-style when FFmpeg wraps an errno.
Status io_error(int averror, const std::string& context) {
  if (averror < 0 && AVUNERROR(averror) > 0 && AVUNERROR(averror) < 4096)
    return Status::Errno(AVUNERROR(averror), context);
  return Status::Error(EIO, context + ": " + error_string(averror));
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

bool RecordingOptions::check(std::string* why) const {
  if (flush_every < 1 || flush_every > 1000) {
    if (why) *why = "flush_every must be in 1..1000 (got " + std::to_string(flush_every) + ")";
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------- writer

struct RecordingWriter::Impl {
  std::string path;
  SourceInfo info;
  RecordingOptions options;
  libav::OutputPtr oc;
  AVStream* stream = nullptr;
  libav::PacketPtr pkt{av_packet_alloc()};
  RecordingStats stats;
  int64_t last_ts = 0;
  int since_flush = 0;
  Status failed;  // a write error ends the recording: later writes repeat it
};

RecordingWriter::RecordingWriter() : impl_(std::make_unique<Impl>()) {}
RecordingWriter::~RecordingWriter() { close(); }
bool RecordingWriter::is_open() const { return impl_->oc != nullptr; }
uint64_t RecordingWriter::frames_written() const { return impl_->stats.frames; }
RecordingStats RecordingWriter::stats() const { return impl_->stats; }

Status RecordingWriter::open(const std::string& path, const SourceInfo& info) {
  return open(path, info, RecordingOptions{});
}

Status RecordingWriter::open(const std::string& path, const SourceInfo& info,
                             const RecordingOptions& options) {
  close();
  Impl& m = *impl_;
  m = Impl{};
  std::string why;
  if (!options.check(&why)) return Status::Error(EINVAL, path + ": " + why);
  if (info.fourcc != kFourccMJPG && pix_fmt_of(info.fourcc) == AV_PIX_FMT_NONE)
    return Status::Error(Status::kUnsupported, path + ": cannot record format " +
                                                   fourcc_to_string(info.fourcc) +
                                                   " (MJPG, YUYV, NV12, GREY, BGR3 only)");
  if (info.width <= 0 || info.height <= 0)
    return Status::Error(EINVAL, path + ": frame size " + std::to_string(info.width) + "x" +
                                     std::to_string(info.height) + " is not positive");

  AVFormatContext* raw = nullptr;
  int r = avformat_alloc_output_context2(&raw, nullptr, "matroska", path.c_str());
  if (r < 0 || !raw) return Status::Error(EIO, path + ": matroska muxer: " + error_string(r));
  libav::OutputPtr oc(raw);
  if (options.bitexact) oc->flags |= AVFMT_FLAG_BITEXACT;

  AVStream* st = avformat_new_stream(oc.get(), nullptr);
  if (!st) return Status::Error(ENOMEM, path + ": cannot add a stream");
  AVCodecParameters* par = st->codecpar;
  par->codec_type = AVMEDIA_TYPE_VIDEO;
  par->width = info.width;
  par->height = info.height;
  if (info.fourcc == kFourccMJPG) {
    par->codec_id = AV_CODEC_ID_MJPEG;
  } else {
    AVPixelFormat pf = pix_fmt_of(info.fourcc);
    par->codec_id = AV_CODEC_ID_RAWVIDEO;
    par->format = pf;
    par->codec_tag = avcodec_pix_fmt_to_codec_tag(pf);
    par->bits_per_coded_sample = av_get_bits_per_pixel(av_pix_fmt_desc_get(pf));
  }
  st->time_base = kMicros;  // a wish: the Matroska muxer uses 1/1000
  if (info.fps > 0) st->avg_frame_rate = av_d2q(info.fps, 1000000);

  int stride = info.stride > 0 ? info.stride : default_stride(info.fourcc, info.width);
  auto tag = [&](const std::string& k, const std::string& v) {
    av_dict_set(&oc->metadata, k.c_str(), v.c_str(), 0);
  };
  tag("title", info.name.empty() ? "mother recording" : "mother recording of " + info.name);
  tag("mother_recording", "1");
  tag("mother_kind", info.kind);
  tag("mother_name", info.name);
  tag("mother_description", info.description);
  tag("mother_fourcc", fourcc_to_string(info.fourcc));
  tag("mother_width", std::to_string(info.width));
  tag("mother_height", std::to_string(info.height));
  tag("mother_stride", std::to_string(stride));
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.6g", info.fps);
  tag("mother_fps", fps);
  for (const auto& [k, v] : info.tags) tag(kTagPrefix + k, v);

  r = avio_open(&oc->pb, path.c_str(), AVIO_FLAG_WRITE);
  if (r < 0) return io_error(r, path + ": cannot create");
  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "allow_raw_vfw", "1", 0);
  {
    LogCapture log;
    r = avformat_write_header(oc.get(), &opts);
    av_dict_free(&opts);
    if (r < 0) {
      avio_closep(&oc->pb);
      std::string detail = log.first_error().empty() ? error_string(r) : log.first_error();
      return Status::Error(EIO, path + ": cannot write the Matroska header: " + detail);
    }
  }
  avio_flush(oc->pb);
  m.path = path;
  m.info = info;
  m.info.stride = stride;
  m.options = options;
  m.stream = st;
  m.oc = std::move(oc);
  return Status::Ok();
}

Status RecordingWriter::write(const Frame& frame) {
  Impl& m = *impl_;
  if (!m.oc) return Status::Error(EINVAL, "recording: write() before open()");
  if (!m.failed.ok()) return m.failed;
  const uint64_t n = m.stats.frames;
  if (frame.fourcc != m.info.fourcc || frame.width != m.info.width || frame.height != m.info.height)
    return Status::Error(
        EINVAL, m.path + ": frame " + std::to_string(n) + " is " + fourcc_to_string(frame.fourcc) +
                    " " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                    ", the recording is " + fourcc_to_string(m.info.fourcc) + " " +
                    std::to_string(m.info.width) + "x" + std::to_string(m.info.height));
  if (frame.fourcc != kFourccMJPG && frame.stride > 0 && frame.stride != m.info.stride)
    return Status::Error(EINVAL, m.path + ": frame " + std::to_string(n) + " has stride " +
                                     std::to_string(frame.stride) + ", the recording " +
                                     std::to_string(m.info.stride));
  int64_t ts = frame.timestamp_us;
  if (n > 0 && ts <= m.last_ts) {
    ts = m.last_ts + 1;
    ++m.stats.timestamps_adjusted;
  }

  AVPacket* p = m.pkt.get();
  av_packet_unref(p);
  int r = av_new_packet(p, int(frame.payload.size()));
  if (r < 0) return Status::Error(ENOMEM, m.path + ": frame " + std::to_string(n));
  if (!frame.payload.empty()) std::memcpy(p->data, frame.payload.data(), frame.payload.size());
  p->stream_index = m.stream->index;
  p->pts = p->dts = av_rescale_q(ts, kMicros, m.stream->time_base);
  if (m.info.fps > 0)
    p->duration = std::max<int64_t>(
        0, av_rescale_q(int64_t(std::llround(1e6 / m.info.fps)), kMicros, m.stream->time_base));
  p->flags |= AV_PKT_FLAG_KEY;
  char record[128];
  int len = std::snprintf(record, sizeof record,
                          "mother n=%" PRIu64 " seq=%" PRIu64 " ts=%" PRId64 " corrupt=%d crc=%08x",
                          n, frame.sequence, ts, frame.corrupt ? 1 : 0, payload_crc(frame.payload));
  uint8_t* side = av_packet_new_side_data(p, AV_PKT_DATA_MATROSKA_BLOCKADDITIONAL, 8 + len);
  if (!side) return Status::Error(ENOMEM, m.path + ": frame " + std::to_string(n));
  AV_WB64(side, 1);  // BlockAddID 1, the only one FFmpeg 5.1's muxer writes
  std::memcpy(side + 8, record, size_t(len));

  {
    LogCapture log;
    r = av_write_frame(m.oc.get(), p);
    if (r >= 0 && ++m.since_flush >= m.options.flush_every) {
      m.since_flush = 0;
      r = av_write_frame(m.oc.get(), nullptr);  // close the cluster: it goes to the file now
      avio_flush(m.oc->pb);
      if (r >= 0 && m.oc->pb->error < 0) r = m.oc->pb->error;
    }
    av_packet_unref(p);
    if (r < 0) {
      m.failed = io_error(r, m.path + ": writing frame " + std::to_string(n));
      return m.failed;
    }
  }
  m.last_ts = ts;
  ++m.stats.frames;
  m.stats.bytes += frame.payload.size();
  return Status::Ok();
}

Status RecordingWriter::close() {
  Impl& m = *impl_;
  if (!m.oc) return Status::Ok();
  Status s;
  {
    LogCapture log;
    int r = av_write_trailer(m.oc.get());
    if (r < 0 && m.failed.ok()) s = io_error(r, m.path + ": finishing the file");
    r = avio_closep(&m.oc->pb);
    if (r < 0 && s.ok() && m.failed.ok()) s = io_error(r, m.path + ": closing");
  }
  m.oc.reset();
  m.stream = nullptr;
  return s;
}

// ---------------------------------------------------------------------------------- reader

struct RecordingReader::Impl {
  std::string path;
  SourceInfo info;
  libav::InputPtr in;
  int stream = -1;
  bool mother = false;    // written by RecordingWriter: frame records expected
  libav::CodecPtr codec;  // set when frames are decoded to BGR3 (not MJPEG or raw)
  libav::SwsPtr sws;
  libav::FramePtr decoded{av_frame_alloc()};
  libav::PacketPtr pkt{av_packet_alloc()};
  bool draining = false;
  uint64_t index = 0;   // frames returned so far
  int64_t last_ts = 0;  // the previous frame's timestamp, µs (index > 0)

  // A frame without a timestamp (a decoder's flushed last frame): the previous one plus one
  // frame interval (1 µs without a frame rate); frame 0 at 0.
  int64_t timestamp_after_last() const {
    if (index == 0) return 0;
    return last_ts + (info.fps > 0 ? std::max<int64_t>(1, std::llround(1e6 / info.fps)) : 1);
  }
  int64_t segment_end = -1;
  Status failed;  // sticky: after damage every read() repeats it

  // A file shorter than its Segment says was cut off: the usual reason for damage at its end.
  std::string truncation() const {
    struct stat st {};
    if (segment_end > 0 && ::stat(path.c_str(), &st) == 0 && st.st_size < segment_end)
      return "file truncated (" + std::to_string(st.st_size) + " bytes, its header says " +
             std::to_string(segment_end) + ")";
    return "";
  }
  Status fail(const std::string& what) {
    std::string cut = truncation();
    failed = Status::Error(Status::kBadInput, path + ": frame " + std::to_string(index) + ": " +
                                                  (cut.empty() ? what : cut + ": " + what));
    return failed;
  }
  Status at_eof() {
    std::string cut = truncation();
    if (!cut.empty()) return fail("frames from here on are lost");
    return Status::End(path + ": end of recording after " + std::to_string(index) + " frames");
  }
  Status fill_from_packet(Frame* f);
  Status read_decoded(Frame* f);
};

RecordingReader::RecordingReader() : impl_(std::make_unique<Impl>()) {}
RecordingReader::~RecordingReader() = default;

void RecordingReader::close() { *impl_ = Impl{}; }

const SourceInfo& RecordingReader::info() const { return impl_->info; }

Status RecordingReader::open(const std::string& path) {
  close();
  Impl& m = *impl_;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Status::Errno(errno, path);
  if (S_ISDIR(st.st_mode)) return Status::Error(Status::kBadInput, path + ": is a directory");

  AVFormatContext* raw = nullptr;
  int r;
  {
    LogCapture log;  // probing chatter about non-video files is not for the user
    r = avformat_open_input(&raw, path.c_str(), nullptr, nullptr);
  }
  if (r < 0) {
    if (r == AVERROR(ENOENT) || r == AVERROR(EACCES)) return io_error(r, path);
    return Status::Error(Status::kBadInput,
                         path + ": not a video file FFmpeg can read (" + error_string(r) + ")");
  }
  m.in.reset(raw);
  m.path = path;
  if (m.in->probe_score <= AVPROBE_SCORE_RETRY) {
    Status s = Status::Error(Status::kBadInput, path + ": not a recognisable video file (at best " +
                                                    m.in->iformat->name + " with probe score " +
                                                    std::to_string(m.in->probe_score) +
                                                    "/100: damaged header?)");
    close();
    return s;
  }
  AVDictionary* md = m.in->metadata;
  auto get = [&](const char* k) -> std::string {
    AVDictionaryEntry* e = av_dict_get(md, k, nullptr, 0);
    return e ? e->value : "";
  };
  m.mother = get("mother_recording") == "1";
  if (!m.mother) {
    LogCapture log;
    r = avformat_find_stream_info(m.in.get(), nullptr);
    if (r < 0) {
      Status s = Status::Error(Status::kBadInput,
                               path + ": cannot read stream info (" + error_string(r) + ")");
      close();
      return s;
    }
  }
  m.stream = av_find_best_stream(m.in.get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (m.stream < 0) {
    close();
    return Status::Error(Status::kBadInput, path + ": has no video stream");
  }
  for (unsigned i = 0; i < m.in->nb_streams; ++i)
    if (int(i) != m.stream) m.in->streams[i]->discard = AVDISCARD_ALL;
  AVStream* vs = m.in->streams[m.stream];
  const AVCodecParameters* par = vs->codecpar;

  SourceInfo& inf = m.info;
  inf.kind = "file";
  inf.name = path;
  inf.width = par->width;
  inf.height = par->height;
  bool is_mkv = std::strstr(m.in->iformat->name, "matroska") != nullptr;
  // Without avformat_find_stream_info() (skipped for recordings: their tags say it all) the
  // demuxer leaves a rawvideo stream's pixel format unset.
  uint32_t raw_fourcc =
      m.mother ? fourcc_from_string(get("mother_fourcc")) : fourcc_of(AVPixelFormat(par->format));
  if (par->codec_id == AV_CODEC_ID_MJPEG) {
    inf.fourcc = kFourccMJPG;
  } else if (par->codec_id == AV_CODEC_ID_RAWVIDEO && raw_fourcc && (m.mother || is_mkv)) {
    inf.fourcc = raw_fourcc;
  } else {
    const AVCodec* dec = avcodec_find_decoder(par->codec_id);
    if (!dec) {
      // close() frees the stream and its parameters: name the codec first (a use after free
      // found by fuzz/fuzz_recording).
      const std::string codec = avcodec_get_name(par->codec_id);
      close();
      return Status::Error(Status::kUnsupported, path + ": no decoder for codec " + codec);
    }
    m.codec.reset(avcodec_alloc_context3(dec));
    if (!m.codec || avcodec_parameters_to_context(m.codec.get(), par) < 0 ||
        (r = avcodec_open2(m.codec.get(), dec, nullptr)) < 0) {
      close();
      return Status::Error(Status::kUnsupported,
                           path + ": cannot open the " + dec->name + " decoder");
    }
    inf.fourcc = kFourccBGR3;
  }
  inf.stride = default_stride(inf.fourcc, inf.width);

  if (m.mother) {
    int stride = std::atoi(get("mother_stride").c_str());
    if (stride > 0) inf.stride = stride;
    std::string name = get("mother_name"), desc = get("mother_description");
    inf.description = "recording of " + (name.empty() ? std::string("?") : name) +
                      (desc.empty() ? "" : " (" + desc + ")");
  } else {
    inf.description =
        std::string(m.in->iformat->long_name ? m.in->iformat->long_name : m.in->iformat->name) +
        ", " + avcodec_get_name(par->codec_id);
  }
  AVDictionaryEntry* e = nullptr;
  const size_t prefix = std::strlen(kTagPrefix);
  while ((e = av_dict_get(md, "", e, AV_DICT_IGNORE_SUFFIX))) {
    std::string k = lower(e->key);
    if (m.mother) {
      if (k.rfind(kTagPrefix, 0) == 0) inf.tags[k.substr(prefix)] = e->value;
    } else {
      inf.tags[k] = e->value;
    }
  }

  // Mean frame rate. Recordings: from the cue index when the demuxer has loaded one (one cue
  // per frame), else what the file declares. Other files: what the stream declares (their
  // index, when there is one, may hold only keyframes: an .mpg's few entries made a 25 fps clip
  // read as 9 fps), the index last.
  auto from_index = [&]() -> double {
    const int entries = avformat_index_get_entries_count(vs);
    if (entries < 2) return 0;
    const AVIndexEntry* a = avformat_index_get_entry(vs, 0);
    const AVIndexEntry* b = avformat_index_get_entry(vs, entries - 1);
    const double span = double(b->timestamp - a->timestamp) * av_q2d(vs->time_base);
    return span > 0 ? (entries - 1) / span : 0;
  };
  auto rate = [](AVRational q) { return q.num > 0 && q.den > 0 ? av_q2d(q) : 0.0; };
  if (m.mother) {
    inf.fps = from_index();
    if (inf.fps <= 0) inf.fps = rate(vs->avg_frame_rate);
    if (inf.fps <= 0) inf.fps = std::atof(get("mother_fps").c_str());
  } else {
    inf.fps = rate(vs->avg_frame_rate);
    if (inf.fps <= 0) inf.fps = rate(vs->r_frame_rate);
    if (inf.fps <= 0) inf.fps = from_index();
  }
  inf.buffer_count = 0;
  m.segment_end = is_mkv ? libav::matroska_segment_end(path) : -1;
  return Status::Ok();
}

Status RecordingReader::Impl::fill_from_packet(Frame* f) {
  const AVPacket* p = pkt.get();
  f->fourcc = info.fourcc;
  f->width = info.width;
  f->height = info.height;
  f->stride = info.stride;
  f->payload.assign(p->data, p->data + p->size);
  AVStream* vs = in->streams[stream];
  int64_t pts = p->pts != AV_NOPTS_VALUE ? p->pts : p->dts;
  if (mother) {
    size_t size = 0;
    const uint8_t* side = av_packet_get_side_data(p, AV_PKT_DATA_MATROSKA_BLOCKADDITIONAL, &size);
    if (!side || size <= 8) return fail("frame record missing (file damaged)");
    std::string rec(reinterpret_cast<const char*>(side) + 8, size - 8);
    uint64_t n = 0, seq = 0;
    int64_t ts = 0;
    int corrupt = 0;
    unsigned crc = 0;
    if (std::sscanf(rec.c_str(),
                    "mother n=%" SCNu64 " seq=%" SCNu64 " ts=%" SCNd64 " corrupt=%d crc=%x", &n,
                    &seq, &ts, &corrupt, &crc) != 5)
      return fail("unreadable frame record '" + rec + "' (file damaged)");
    if (n != index)
      return fail("the file continues with frame " + std::to_string(n) +
                  ": frames are missing (file damaged)");
    if (crc != payload_crc(f->payload)) return fail("payload checksum mismatch (file damaged)");
    f->sequence = seq;
    f->timestamp_us = ts;
    f->corrupt = corrupt != 0;
  } else {
    f->sequence = index;
    f->timestamp_us =
        pts == AV_NOPTS_VALUE ? timestamp_after_last() : av_rescale_q(pts, vs->time_base, kMicros);
    f->corrupt = false;
    size_t want = image_bytes(info.fourcc, info.width, info.height, info.stride);
    if (want && size_t(p->size) != want)
      return fail("raw frame of " + std::to_string(p->size) + " bytes, expected " +
                  std::to_string(want));
  }
  last_ts = f->timestamp_us;
  ++index;
  return Status::Ok();
}

Status RecordingReader::Impl::read_decoded(Frame* f) {
  AVStream* vs = in->streams[stream];
  for (;;) {
    int r = avcodec_receive_frame(codec.get(), decoded.get());
    if (r == 0) {
      const AVFrame* d = decoded.get();
      if (d->width != info.width || d->height != info.height)
        return fail("decoded size changed to " + std::to_string(d->width) + "x" +
                    std::to_string(d->height));
      sws.reset(sws_getCachedContext(sws.release(), d->width, d->height, AVPixelFormat(d->format),
                                     d->width, d->height, AV_PIX_FMT_BGR24, SWS_BILINEAR, nullptr,
                                     nullptr, nullptr));
      if (!sws) return fail("cannot convert pixel format to BGR");
      f->fourcc = kFourccBGR3;
      f->width = d->width;
      f->height = d->height;
      f->stride = d->width * 3;
      f->payload.resize(size_t(f->stride) * d->height);
      uint8_t* dst[4] = {f->payload.data(), nullptr, nullptr, nullptr};
      int dst_stride[4] = {f->stride, 0, 0, 0};
      sws_scale(sws.get(), d->data, d->linesize, 0, d->height, dst, dst_stride);
      int64_t pts = d->best_effort_timestamp;
      f->timestamp_us = pts != AV_NOPTS_VALUE ? av_rescale_q(pts, vs->time_base, kMicros)
                                              : timestamp_after_last();
      f->sequence = index;
      f->corrupt = (d->flags & AV_FRAME_FLAG_CORRUPT) != 0;
      av_frame_unref(decoded.get());
      last_ts = f->timestamp_us;
      ++index;
      return Status::Ok();
    }
    if (r == AVERROR_EOF) return at_eof();
    if (r != AVERROR(EAGAIN)) return fail("cannot decode: " + error_string(r));
    if (draining) return at_eof();
    av_packet_unref(pkt.get());
    {
      LogCapture log;
      r = av_read_frame(in.get(), pkt.get());
      if (r >= 0 && !log.first_error().empty())
        return fail("damaged data (" + log.first_error() + ")");
    }
    if (r == AVERROR_EOF) {
      draining = true;
      avcodec_send_packet(codec.get(), nullptr);
      continue;
    }
    if (r < 0) return fail("read error: " + error_string(r));
    if (pkt->stream_index != stream) continue;
    r = avcodec_send_packet(codec.get(), pkt.get());
    if (r < 0 && r != AVERROR(EAGAIN) && r != AVERROR_INVALIDDATA)
      return fail("cannot decode: " + error_string(r));
  }
}

Status RecordingReader::read(Frame* frame) {
  Impl& m = *impl_;
  if (!m.failed.ok()) return m.failed;
  if (!m.in) return Status::Error(EINVAL, "recording: read() before open()");
  if (m.codec) return m.read_decoded(frame);
  for (;;) {
    av_packet_unref(m.pkt.get());
    int r;
    std::string damage;
    {
      LogCapture log;
      r = av_read_frame(m.in.get(), m.pkt.get());
      damage = log.first_error();
    }
    if (!damage.empty()) return m.fail("damaged data (" + damage + ")");
    if (r == AVERROR_EOF) return m.at_eof();
    if (r < 0) return m.fail("read error: " + error_string(r));
    if (m.pkt->stream_index != m.stream) continue;
    Status s = m.fill_from_packet(frame);
    av_packet_unref(m.pkt.get());
    return s;
  }
}

Status RecordingReader::rewind() {
  Impl& m = *impl_;
  if (m.path.empty()) return Status::Error(EINVAL, "recording: rewind() before open()");
  std::string path = m.path;
  return open(path);
}

}  // namespace mother::capture
