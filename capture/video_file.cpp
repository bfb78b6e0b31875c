// Any libavformat video as a FrameSource of decoded BGR3 frames (see video_file.hpp).
#include "capture/video_file.hpp"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "capture/libav_util.hpp"
#include "capture/replay_pacer.hpp"

namespace mother::capture {

namespace {

using libav::error_string;
using libav::LogCapture;

constexpr AVRational kMicros = {1, 1000000};

// The file opened and its best video stream found, or why not (naming the file).
Status open_input(const std::string& path, libav::InputPtr* in) {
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
    if (r == AVERROR(ENOENT) || r == AVERROR(EACCES)) return Status::Errno(AVUNERROR(r), path);
    return Status::Error(Status::kBadInput,
                         path + ": not a video file FFmpeg can read (" + error_string(r) + ")");
  }
  in->reset(raw);
  if ((*in)->probe_score <= AVPROBE_SCORE_RETRY)
    return Status::Error(Status::kBadInput, path + ": not a recognisable video file (at best " +
                                                (*in)->iformat->name + " with probe score " +
                                                std::to_string((*in)->probe_score) + "/100)");
  return Status::Ok();
}

Status find_video(const std::string& path, AVFormatContext* in, int* stream) {
  {
    LogCapture log;
    int r = avformat_find_stream_info(in, nullptr);
    if (r < 0)
      return Status::Error(Status::kBadInput,
                           path + ": cannot read stream info (" + error_string(r) + ")");
  }
  *stream = av_find_best_stream(in, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (*stream < 0) return Status::Error(Status::kBadInput, path + ": has no video stream");
  return Status::Ok();
}

class VideoFileSource : public FrameSource {
 public:
  VideoFileSource(std::string path, const SourceOptions& options)
      : path_(std::move(path)), options_(options) {}

  Status open() {
    in_.reset();
    codec_.reset();
    Status s = open_input(path_, &in_);
    if (s.ok()) s = find_video(path_, in_.get(), &stream_);
    if (!s.ok()) return s;
    for (unsigned i = 0; i < in_->nb_streams; ++i)
      if (int(i) != stream_) in_->streams[i]->discard = AVDISCARD_ALL;
    AVStream* vs = in_->streams[stream_];
    const AVCodecParameters* par = vs->codecpar;
    const AVCodec* dec = avcodec_find_decoder(par->codec_id);
    if (!dec)
      return Status::Error(Status::kUnsupported,
                           path_ + ": no decoder for codec " + avcodec_get_name(par->codec_id));
    codec_.reset(avcodec_alloc_context3(dec));
    int r = -1;
    if (codec_ && avcodec_parameters_to_context(codec_.get(), par) >= 0) {
      codec_->pkt_timebase = vs->time_base;
      codec_->thread_count = 1;  // the capture thread's core; the machine's others are busy
      r = avcodec_open2(codec_.get(), dec, nullptr);
    }
    if (r < 0)
      return Status::Error(Status::kUnsupported,
                           path_ + ": cannot open the " + dec->name + " decoder");
    if (par->width <= 0 || par->height <= 0)
      return Status::Error(Status::kBadInput, path_ + ": video stream without a frame size");
    time_base_ = vs->time_base;
    start_pts_ = vs->start_time;  // AV_NOPTS_VALUE: the first frame's time is taken instead
    double fps = vs->avg_frame_rate.num > 0 ? av_q2d(vs->avg_frame_rate) : 0;
    if (fps <= 0 && vs->r_frame_rate.num > 0) fps = av_q2d(vs->r_frame_rate);
    interval_us_ = fps > 0 ? std::llround(1e6 / fps) : 40000;
    info_ = SourceInfo{};
    info_.kind = "file";
    info_.name = path_;
    info_.description =
        std::string(in_->iformat->long_name ? in_->iformat->long_name : in_->iformat->name) + ", " +
        avcodec_get_name(par->codec_id) + " decoded to BGR3";
    info_.fourcc = kFourccBGR3;
    info_.width = par->width;
    info_.height = par->height;
    info_.stride = default_stride(kFourccBGR3, par->width);
    info_.fps = fps;
    info_.buffer_count = 0;
    AVDictionaryEntry* e = nullptr;
    while ((e = av_dict_get(in_->metadata, "", e, AV_DICT_IGNORE_SUFFIX))) {
      std::string k = e->key;
      for (char& c : k) c = char(std::tolower(static_cast<unsigned char>(c)));
      info_.tags[k] = e->value;
    }
    draining_ = false;
    index_ = 0;
    return Status::Ok();
  }

  Status start() override {
    started_ = true;
    pacer_.restart();
    return Status::Ok();
  }

  Status next(Frame* frame, int timeout_ms) override {
    if (!started_) return Status::Error(EINVAL, path_ + ": next() before start()");
    if (!pending_valid_) {
      Status s = fetch();
      if (!s.ok()) return s;
    }
    if (options_.paced) {
      Status w = pacer_.wait(pending_.timestamp_us, timeout_ms, path_);
      if (!w.ok()) return w;
    }
    std::swap(*frame, pending_);
    pending_valid_ = false;
    ++stats_.delivered;
    if (frame->corrupt) ++stats_.corrupt;
    return Status::Ok();
  }

  Status stop() override {
    started_ = false;
    return Status::Ok();
  }
  const SourceInfo& info() const override { return info_; }
  SourceStats stats() const override { return stats_; }

 private:
  // The next decoded frame into pending_; at the end, with `loop`, the file again, its
  // sequences and timestamps continuing past the last frame delivered.
  Status fetch() {
    Status s = decode_one(&pending_);
    if (s.is_end() && options_.loop && index_ > 0) {
      const uint64_t seq_base = seq_base_ + index_;
      const int64_t ts_base = last_ts_ + interval_us_;
      s = open();
      if (!s.ok()) return s;
      seq_base_ = seq_base;
      ts_base_ = ts_base;
      have_last_ = false;
      s = decode_one(&pending_);
    }
    if (s.ok()) pending_valid_ = true;
    return s;
  }

  Status fail(const std::string& what) {
    return Status::Error(Status::kBadInput,
                         path_ + ": frame " + std::to_string(index_) + ": " + what);
  }

  Status decode_one(Frame* f) {
    for (;;) {
      int r = avcodec_receive_frame(codec_.get(), decoded_.get());
      if (r == 0) return convert(f);
      if (r == AVERROR_EOF || (r == AVERROR(EAGAIN) && draining_))
        return Status::End(path_ + ": end of video after " + std::to_string(index_) + " frames");
      if (r != AVERROR(EAGAIN)) return fail("cannot decode: " + error_string(r));
      av_packet_unref(pkt_.get());
      {
        LogCapture log;  // damaged packets: counted, not printed
        r = av_read_frame(in_.get(), pkt_.get());
      }
      if (r == AVERROR_EOF) {
        draining_ = true;
        avcodec_send_packet(codec_.get(), nullptr);
        continue;
      }
      if (r < 0) return fail("read error: " + error_string(r));
      if (pkt_->stream_index != stream_) continue;
      LogCapture log;
      r = avcodec_send_packet(codec_.get(), pkt_.get());
      if (r == AVERROR_INVALIDDATA || !log.first_error().empty()) {
        ++stats_.corrupt;  // a damaged packet: skipped, as players do
      } else if (r < 0 && r != AVERROR(EAGAIN)) {
        return fail("cannot decode: " + error_string(r));
      }
    }
  }

  Status convert(Frame* f) {
    const AVFrame* d = decoded_.get();
    const int w = info_.width, h = info_.height;
    sws_.reset(sws_getCachedContext(sws_.release(), d->width, d->height, AVPixelFormat(d->format),
                                    w, h, AV_PIX_FMT_BGR24, SWS_BILINEAR, nullptr, nullptr,
                                    nullptr));
    if (!sws_) {
      av_frame_unref(decoded_.get());
      return fail("cannot convert pixel format " + std::to_string(d->format) + " to BGR");
    }
    f->fourcc = kFourccBGR3;
    f->width = w;
    f->height = h;
    f->stride = info_.stride;
    f->payload.resize(size_t(f->stride) * size_t(h));
    uint8_t* dst[4] = {f->payload.data(), nullptr, nullptr, nullptr};
    int dst_stride[4] = {f->stride, 0, 0, 0};
    sws_scale(sws_.get(), d->data, d->linesize, 0, d->height, dst, dst_stride);
    f->corrupt = (d->flags & AV_FRAME_FLAG_CORRUPT) != 0;
    f->sequence = seq_base_ + index_;
    // Presentation time from the stream's start; missing or non-increasing → one interval on.
    int64_t pts = d->best_effort_timestamp != AV_NOPTS_VALUE ? d->best_effort_timestamp : d->pts;
    const int64_t step =
        d->pkt_duration > 0 ? av_rescale_q(d->pkt_duration, time_base_, kMicros) : interval_us_;
    int64_t ts = 0;
    bool have = pts != AV_NOPTS_VALUE;
    if (have) {
      if (start_pts_ == AV_NOPTS_VALUE) start_pts_ = pts;
      ts = ts_base_ + av_rescale_q(pts - start_pts_, time_base_, kMicros);
    }
    if (have_last_ && (!have || ts <= last_ts_)) {
      ts = last_ts_ + std::max<int64_t>(step, 1);
    } else if (!have_last_ && !have) {
      ts = ts_base_;
    }
    f->timestamp_us = ts;
    last_ts_ = ts;
    have_last_ = true;
    ++index_;
    av_frame_unref(decoded_.get());
    return Status::Ok();
  }

  std::string path_;
  SourceOptions options_;
  SourceInfo info_;
  SourceStats stats_;
  libav::InputPtr in_;
  int stream_ = -1;
  libav::CodecPtr codec_;
  libav::SwsPtr sws_;
  libav::FramePtr decoded_{av_frame_alloc()};
  libav::PacketPtr pkt_{av_packet_alloc()};
  AVRational time_base_{1, 1};
  int64_t start_pts_ = AV_NOPTS_VALUE;
  int64_t interval_us_ = 40000;
  bool draining_ = false;
  uint64_t index_ = 0;  // frames decoded in this pass
  Frame pending_;
  bool pending_valid_ = false;
  bool started_ = false;
  ReplayPacer pacer_;
  bool have_last_ = false;
  int64_t last_ts_ = 0;
  uint64_t seq_base_ = 0;  // loop: sequences and timestamps of earlier passes
  int64_t ts_base_ = 0;
};

bool is_known_raw(int pix_fmt) {
  return pix_fmt == AV_PIX_FMT_YUYV422 || pix_fmt == AV_PIX_FMT_NV12 ||
         pix_fmt == AV_PIX_FMT_GRAY8 || pix_fmt == AV_PIX_FMT_BGR24;
}

}  // namespace

bool is_decoded_video_file(const std::string& path) {
  libav::InputPtr in;
  int stream = -1;
  if (!open_input(path, &in).ok()) return false;
  AVDictionaryEntry* e = av_dict_get(in->metadata, "mother_recording", nullptr, 0);
  if (e && std::strcmp(e->value, "1") == 0) return false;  // a recording: bit-exact replay
  if (!find_video(path, in.get(), &stream).ok()) return false;
  const AVCodecParameters* par = in->streams[stream]->codecpar;
  const bool mkv = std::strstr(in->iformat->name, "matroska") != nullptr;
  if (par->codec_id == AV_CODEC_ID_MJPEG) return false;
  if (par->codec_id == AV_CODEC_ID_RAWVIDEO && mkv && is_known_raw(par->format)) return false;
  return true;
}

Status open_video_file_source(const std::string& path, const SourceOptions& options,
                              std::unique_ptr<FrameSource>* out) {
  auto src = std::make_unique<VideoFileSource>(path, options);
  Status s = src->open();
  if (!s.ok()) return s;
  *out = std::move(src);
  return Status::Ok();
}

}  // namespace mother::capture
