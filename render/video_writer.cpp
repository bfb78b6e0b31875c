// render/video_writer.cpp — libavformat/libavcodec video (+ AAC audio) writer, RAII throughout.
#include "render/video_writer.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "capture/libav_util.hpp"

extern "C" {
#include <libavutil/channel_layout.h>
#include <libavutil/opt.h>
}

namespace mother::render {

using base::Status;
namespace libav = capture::libav;

bool VideoOptions::check(std::string* why) const {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(fps > 0 && fps <= 240)) return bad("fps must be in (0, 240]");
  if (quality < 0 || quality > 51) return bad("quality must be in 0..51");
  if (codec != "auto" && codec != "h264" && codec != "mpeg4")
    return bad("codec must be auto, h264 or mpeg4 (got '" + codec + "')");
  if (audio_sample_rate < 0 || audio_sample_rate > 192000)
    return bad("audio_sample_rate must be 0 (no audio) or a rate up to 192000 Hz");
  if (audio_sample_rate > 0 && (audio_bitrate < 16000 || audio_bitrate > 320000))
    return bad("audio_bitrate must be in 16000..320000");
  if (threads < 0 || threads > 16) return bad("threads must be in 0..16");
  return true;
}

struct VideoWriter::Impl {
  std::string path;
  VideoOptions options;
  int width = 0, height = 0;
  libav::OutputPtr oc;
  libav::CodecPtr venc, aenc;
  AVStream *vst = nullptr, *ast = nullptr;
  libav::FramePtr vframe, aframe;
  libav::PacketPtr pkt{av_packet_alloc()};
  libav::SwsPtr sws;
  std::string codec_name;
  int64_t frames = 0;
  int64_t audio_given = 0;     // samples received
  int64_t audio_encoded = 0;   // samples sent to the encoder
  std::vector<int16_t> audio;  // received, not yet encoded (front = sample audio_encoded)
  Status failed;

  Status error(const std::string& what, int r) {
    failed = Status::Error(EIO, path + ": " + what + ": " + libav::error_string(r));
    return failed;
  }

  // Drains the encoder's packets into the muxer.
  Status drain(AVCodecContext* enc, AVStream* st) {
    for (;;) {
      int r = avcodec_receive_packet(enc, pkt.get());
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return Status::Ok();
      if (r < 0) return error("encoder", r);
      av_packet_rescale_ts(pkt.get(), enc->time_base, st->time_base);
      pkt->stream_index = st->index;
      r = av_interleaved_write_frame(oc.get(), pkt.get());  // takes the packet's reference
      if (r < 0) return error("cannot write a packet", r);
    }
  }

  // Encodes whole audio frames up to the video's current time (or everything when `all`).
  Status pump_audio(bool all) {
    if (!aenc) return Status::Ok();
    const int n = aenc->frame_size > 0 ? aenc->frame_size : 1024;
    const int64_t video_until =
        int64_t(std::ceil(double(frames) / options.fps * options.audio_sample_rate));
    size_t used = 0;
    while (audio.size() - used >= size_t(n) || (all && audio.size() > used)) {
      if (!all && audio_encoded >= video_until) break;
      const int count = int(std::min<size_t>(n, audio.size() - used));
      int r = av_frame_make_writable(aframe.get());
      if (r < 0) return error("audio frame", r);
      aframe->nb_samples = count;
      float* dst = reinterpret_cast<float*>(aframe->data[0]);
      for (int i = 0; i < count; ++i) dst[i] = float(audio[used + i]) / 32768.0f;
      aframe->pts = audio_encoded;
      r = avcodec_send_frame(aenc.get(), aframe.get());
      if (r < 0) return error("AAC encoder", r);
      audio_encoded += count;
      used += size_t(count);
      Status s = drain(aenc.get(), ast);
      if (!s.ok()) return s;
    }
    audio.erase(audio.begin(), audio.begin() + ptrdiff_t(used));
    return Status::Ok();
  }
};

VideoWriter::VideoWriter() : impl_(std::make_unique<Impl>()) {}
VideoWriter::~VideoWriter() { close(); }
bool VideoWriter::is_open() const { return impl_->oc != nullptr; }
int64_t VideoWriter::frames_written() const { return impl_->frames; }
int64_t VideoWriter::audio_samples_written() const { return impl_->audio_given; }
const std::string& VideoWriter::codec_name() const { return impl_->codec_name; }

namespace {

const AVCodec* pick_video_encoder(const std::string& which) {
  if (which == "auto" || which == "h264") {
    if (const AVCodec* c = avcodec_find_encoder_by_name("libx264")) return c;
    if (which == "h264") return nullptr;
  }
  return avcodec_find_encoder(AV_CODEC_ID_MPEG4);
}

}  // namespace

Status VideoWriter::open(const std::string& path, int width, int height,
                         const VideoOptions& options) {
  close();
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  libav::LogCapture quiet;  // keeps libx264's banner and statistics off the user's terminal
  m.path = path;
  std::string why;
  if (!options.check(&why)) return Status::Error(EINVAL, path + ": " + why);
  if (width <= 0 || height <= 0 || width % 2 || height % 2)
    return Status::Error(EINVAL, path + ": frame size " + std::to_string(width) + "x" +
                                     std::to_string(height) +
                                     " must be positive and even (4:2:0 chroma)");
  m.options = options;
  m.width = width;
  m.height = height;

  AVFormatContext* raw = nullptr;
  int r = avformat_alloc_output_context2(&raw, nullptr, nullptr, path.c_str());
  if (r < 0 || !raw)
    return Status::Error(EINVAL, path +
                                     ": no container for this file name (use .mp4, .mkv, "
                                     ".mov or .avi): " +
                                     libav::error_string(r));
  libav::OutputPtr oc(raw);
  const bool global_header = oc->oformat->flags & AVFMT_GLOBALHEADER;

  // ---- video
  const AVCodec* vc = pick_video_encoder(options.codec);
  if (!vc)
    return Status::Error(
        Status::kUnsupported,
        path + ": FFmpeg has no " +
            (options.codec == "h264" ? std::string("H.264 (libx264)") : std::string("MPEG-4")) +
            " encoder");
  m.codec_name = vc->name;
  m.venc.reset(avcodec_alloc_context3(vc));
  if (!m.venc) return Status::Error(ENOMEM, path + ": cannot allocate the video encoder");
  AVCodecContext* ve = m.venc.get();
  const AVRational rate = av_d2q(options.fps, 100000);
  ve->width = width;
  ve->height = height;
  ve->pix_fmt = AV_PIX_FMT_YUV420P;
  ve->framerate = rate;
  ve->time_base = av_inv_q(rate);
  ve->gop_size = std::max(1, int(std::lround(options.fps * 2)));
  ve->thread_count = options.threads;
  if (global_header) ve->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* vopts = nullptr;
  if (m.codec_name == "libx264") {
    av_dict_set(&vopts, "preset", "veryfast", 0);
    av_dict_set(&vopts, "crf", std::to_string(options.quality).c_str(), 0);
  } else {
    // CRF 0..51 → qscale 2..31 (MPEG-4 Part 2 has no CRF).
    const int q = std::clamp(2 + options.quality * 29 / 51, 2, 31);
    ve->flags |= AV_CODEC_FLAG_QSCALE;
    ve->global_quality = FF_QP2LAMBDA * q;
    ve->max_b_frames = 0;
  }
  r = avcodec_open2(ve, vc, &vopts);
  av_dict_free(&vopts);
  if (r < 0) return m.error(std::string("cannot open the ") + vc->name + " encoder", r);
  m.vst = avformat_new_stream(oc.get(), nullptr);
  if (!m.vst) return Status::Error(ENOMEM, path + ": cannot add the video stream");
  m.vst->time_base = ve->time_base;
  m.vst->avg_frame_rate = rate;
  r = avcodec_parameters_from_context(m.vst->codecpar, ve);
  if (r < 0) return m.error("video stream parameters", r);
  m.vframe.reset(av_frame_alloc());
  m.vframe->format = ve->pix_fmt;
  m.vframe->width = width;
  m.vframe->height = height;
  r = av_frame_get_buffer(m.vframe.get(), 0);
  if (r < 0) return m.error("video frame", r);
  m.sws.reset(sws_getContext(width, height, AV_PIX_FMT_BGR24, width, height, AV_PIX_FMT_YUV420P,
                             SWS_BILINEAR, nullptr, nullptr, nullptr));
  if (!m.sws) return Status::Error(ENOMEM, path + ": cannot set up BGR → YUV conversion");

  // ---- audio
  if (options.audio_sample_rate > 0) {
    const AVCodec* ac = avcodec_find_encoder(AV_CODEC_ID_AAC);
    if (!ac) return Status::Error(Status::kUnsupported, path + ": FFmpeg has no AAC encoder");
    if (ac->supported_samplerates) {
      bool ok = false;
      for (const int* s = ac->supported_samplerates; *s; ++s) ok |= *s == options.audio_sample_rate;
      if (!ok)
        return Status::Error(EINVAL, path + ": AAC cannot encode " +
                                         std::to_string(options.audio_sample_rate) +
                                         " Hz audio (use 8000, 16000, 22050, 44100, 48000…)");
    }
    m.aenc.reset(avcodec_alloc_context3(ac));
    if (!m.aenc) return Status::Error(ENOMEM, path + ": cannot allocate the audio encoder");
    AVCodecContext* ae = m.aenc.get();
    ae->sample_fmt = AV_SAMPLE_FMT_FLTP;  // FFmpeg's AAC encoder takes planar float only
    ae->sample_rate = options.audio_sample_rate;
    av_channel_layout_default(&ae->ch_layout, 1);
    ae->bit_rate = options.audio_bitrate;
    ae->time_base = AVRational{1, options.audio_sample_rate};
    if (global_header) ae->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    r = avcodec_open2(ae, ac, nullptr);
    if (r < 0) return m.error("cannot open the AAC encoder", r);
    m.ast = avformat_new_stream(oc.get(), nullptr);
    if (!m.ast) return Status::Error(ENOMEM, path + ": cannot add the audio stream");
    m.ast->time_base = ae->time_base;
    r = avcodec_parameters_from_context(m.ast->codecpar, ae);
    if (r < 0) return m.error("audio stream parameters", r);
    m.aframe.reset(av_frame_alloc());
    m.aframe->format = ae->sample_fmt;
    m.aframe->sample_rate = ae->sample_rate;
    av_channel_layout_copy(&m.aframe->ch_layout, &ae->ch_layout);
    m.aframe->nb_samples = ae->frame_size > 0 ? ae->frame_size : 1024;
    r = av_frame_get_buffer(m.aframe.get(), 0);
    if (r < 0) return m.error("audio frame", r);
  }

  r = avio_open(&oc->pb, path.c_str(), AVIO_FLAG_WRITE);
  if (r < 0) return Status::Error(EIO, path + ": cannot create: " + libav::error_string(r));
  {
    quiet.clear();
    r = avformat_write_header(oc.get(), nullptr);
    if (r < 0) {
      avio_closep(&oc->pb);
      std::string detail =
          quiet.first_error().empty() ? libav::error_string(r) : quiet.first_error();
      return Status::Error(EIO, path + ": cannot write the header: " + detail);
    }
  }
  m.oc = std::move(oc);
  return Status::Ok();
}

Status VideoWriter::write(const cv::Mat& bgr) {
  Impl& m = *impl_;
  if (!m.oc) return Status::Error(EINVAL, m.path + ": video write() before open()");
  if (!m.failed.ok()) return m.failed;
  if (bgr.type() != CV_8UC3 || bgr.cols != m.width || bgr.rows != m.height)
    return Status::Error(EINVAL, m.path + ": frame " + std::to_string(m.frames) + " is " +
                                     std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                                     (bgr.type() == CV_8UC3 ? "" : " (not CV_8UC3)") +
                                     ", the video is " + std::to_string(m.width) + "x" +
                                     std::to_string(m.height) + " BGR");
  libav::LogCapture quiet;
  int r = av_frame_make_writable(m.vframe.get());
  if (r < 0) return m.error("video frame", r);
  const uint8_t* src[1] = {bgr.data};
  const int stride[1] = {int(bgr.step[0])};
  sws_scale(m.sws.get(), src, stride, 0, m.height, m.vframe->data, m.vframe->linesize);
  m.vframe->pts = m.frames;
  r = avcodec_send_frame(m.venc.get(), m.vframe.get());
  if (r < 0) return m.error("video encoder, frame " + std::to_string(m.frames), r);
  ++m.frames;
  Status s = m.drain(m.venc.get(), m.vst);
  if (!s.ok()) return s;
  return m.pump_audio(false);
}

Status VideoWriter::write_audio(const int16_t* samples, size_t count) {
  Impl& m = *impl_;
  if (!m.oc) return Status::Error(EINVAL, m.path + ": write_audio() before open()");
  if (!m.failed.ok()) return m.failed;
  if (!m.aenc)
    return Status::Error(EINVAL, m.path + ": opened without audio (audio_sample_rate = 0)");
  libav::LogCapture quiet;
  m.audio.insert(m.audio.end(), samples, samples + count);
  m.audio_given += int64_t(count);
  return m.pump_audio(false);
}

Status VideoWriter::close() {
  Impl& m = *impl_;
  if (!m.oc) return m.failed;
  libav::LogCapture quiet;
  Status s = m.failed;
  if (s.ok()) s = m.pump_audio(true);
  if (s.ok()) {
    avcodec_send_frame(m.venc.get(), nullptr);
    s = m.drain(m.venc.get(), m.vst);
  }
  if (s.ok() && m.aenc) {
    avcodec_send_frame(m.aenc.get(), nullptr);
    s = m.drain(m.aenc.get(), m.ast);
  }
  if (s.ok()) {
    int r = av_write_trailer(m.oc.get());
    if (r < 0) s = m.error("cannot finish the file", r);
  }
  avio_closep(&m.oc->pb);
  m.oc.reset();
  m.venc.reset();  // libx264 logs its statistics here
  m.aenc.reset();
  m.failed = s;
  return s;
}

}  // namespace mother::render
