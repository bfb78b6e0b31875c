// `file:` sources over ordinary video files (the natural issue: --source takes any video that
// libavformat reads). Clips are written here with libav's own encoders — MPEG-4 part 2 in .mp4
// and .avi (with B-frames, so decode order differs from display order), MPEG-1 in an MPEG
// program stream (.mpg, 90 kHz timestamps that do not start at 0) and GIF — then read back
// through open_source(): frame count, sequence numbers, timestamps in µs from the stream's pts,
// pixels (a square that moves, a red stripe that must stay red: BGR order), paced replay and
// the errors that name the file. Plus the real webcam clip of ../shared/realdata when present.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "capture/decode.hpp"
#include "capture/libav_util.hpp"
#include "capture/source.hpp"

namespace mother::capture {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("mother_video_src_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

constexpr int kW = 96, kH = 64;

// Frame k: dark grey, a red stripe on top (rows 0..11), a white 12×12 square at x = 8 + 4k.
cv::Mat draw(int k) {
  cv::Mat m(kH, kW, CV_8UC3, cv::Scalar(40, 40, 40));
  m(cv::Rect(0, 0, kW, 12)).setTo(cv::Scalar(0, 0, 230));
  m(cv::Rect(8 + 4 * k, 30, 12, 12)).setTo(cv::Scalar(240, 240, 240));
  return m;
}

// Encodes `n` frames of draw() at `fps` with libav's `codec` into `path` (container by name).
// Returns "" or what failed.
std::string write_clip(const std::string& path, const char* codec, AVPixelFormat pix, int fps,
                       int n, int b_frames) {
  AVFormatContext* raw = nullptr;
  if (avformat_alloc_output_context2(&raw, nullptr, nullptr, path.c_str()) < 0 || !raw)
    return "no muxer for " + path;
  libav::OutputPtr oc(raw);
  const AVCodec* enc = avcodec_find_encoder_by_name(codec);
  if (!enc) return std::string("no encoder ") + codec;
  AVStream* st = avformat_new_stream(oc.get(), nullptr);
  libav::CodecPtr cc(avcodec_alloc_context3(enc));
  cc->width = kW;
  cc->height = kH;
  cc->pix_fmt = pix;
  cc->time_base = {1, fps};
  cc->framerate = {fps, 1};
  cc->gop_size = 6;
  cc->max_b_frames = b_frames;
  cc->flags |= AV_CODEC_FLAG_QSCALE;
  cc->global_quality = FF_QP2LAMBDA * 2;  // near-lossless: the pixel checks stay tight
  if (oc->oformat->flags & AVFMT_GLOBALHEADER) cc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if (avcodec_open2(cc.get(), enc, nullptr) < 0) return std::string("cannot open ") + codec;
  avcodec_parameters_from_context(st->codecpar, cc.get());
  st->time_base = cc->time_base;
  if (avio_open(&oc->pb, path.c_str(), AVIO_FLAG_WRITE) < 0) return "cannot create " + path;
  std::string err;
  if (avformat_write_header(oc.get(), nullptr) < 0) err = "cannot write the header";
  libav::SwsPtr sws(
      sws_getContext(kW, kH, AV_PIX_FMT_BGR24, kW, kH, pix, SWS_POINT, nullptr, nullptr, nullptr));
  libav::FramePtr fr(av_frame_alloc());
  libav::PacketPtr pkt(av_packet_alloc());
  fr->format = pix;
  fr->width = kW;
  fr->height = kH;
  if (err.empty() && av_frame_get_buffer(fr.get(), 0) < 0) err = "no frame buffer";
  auto drain = [&] {
    while (avcodec_receive_packet(cc.get(), pkt.get()) == 0) {
      if (pkt->duration == 0) pkt->duration = 1;  // one frame: mp4 drops a last sample of 0
      av_packet_rescale_ts(pkt.get(), cc->time_base, st->time_base);
      pkt->stream_index = st->index;
      if (av_interleaved_write_frame(oc.get(), pkt.get()) < 0) err = "cannot write a packet";
    }
  };
  for (int k = 0; k < n && err.empty(); ++k) {
    av_frame_make_writable(fr.get());
    cv::Mat bgr = draw(k);
    const uint8_t* src[1] = {bgr.data};
    int src_stride[1] = {int(bgr.step)};
    sws_scale(sws.get(), src, src_stride, 0, kH, fr->data, fr->linesize);
    fr->pts = k;
    if (avcodec_send_frame(cc.get(), fr.get()) < 0) err = "cannot encode";
    drain();
  }
  avcodec_send_frame(cc.get(), nullptr);
  drain();
  if (err.empty() && av_write_trailer(oc.get()) < 0) err = "cannot write the trailer";
  avio_closep(&oc->pb);
  return err;
}

std::vector<Frame> read_all(const std::string& spec, const SourceOptions& opt, Status* end,
                            SourceInfo* info = nullptr) {
  std::vector<Frame> out;
  std::unique_ptr<FrameSource> src;
  *end = open_source(spec, opt, &src);
  if (!end->ok()) return out;
  if (info) *info = src->info();
  *end = src->start();
  Frame f;
  while (end->ok() || end->is_timeout()) {
    *end = src->next(&f, 1000);
    if (end->ok()) out.push_back(f);
  }
  return out;
}

// x of the bright square's centroid, or −1 when there is none.
double square_x(const cv::Mat& gray) {
  cv::Mat mask = gray > 160;
  mask(cv::Rect(0, 0, kW, 12)).setTo(0);
  cv::Moments m = cv::moments(mask, true);
  return m.m00 > 0 ? m.m10 / m.m00 : -1;
}

struct ClipCase {
  const char* name;  // file name: its extension picks the muxer
  const char* codec;
  AVPixelFormat pix;
  int fps, b_frames;
  bool colour;  // GIF here is grey: no red stripe to check
};

class VideoFileSource : public ::testing::TestWithParam<ClipCase> {};

TEST_P(VideoFileSource, DeliversEveryFrameWithPtsTimestampsAndTheRightPixels) {
  const ClipCase& c = GetParam();
  const std::string path = (temp_dir() / c.name).string();
  const int n = 12;
  ASSERT_EQ(write_clip(path, c.codec, c.pix, c.fps, n, c.b_frames), "");
  Status end;
  SourceInfo info;
  std::vector<Frame> frames = read_all("file:" + path, {}, &end, &info);
  EXPECT_TRUE(end.is_end()) << end.message;
  EXPECT_EQ(info.kind, "file");
  EXPECT_EQ(info.fourcc, kFourccBGR3);
  EXPECT_NE(info.description.find("decoded to BGR3"), std::string::npos) << info.description;
  EXPECT_EQ(info.width, kW);
  EXPECT_EQ(info.height, kH);
  EXPECT_NEAR(info.fps, c.fps, 0.01 * c.fps);
  ASSERT_EQ(frames.size(), size_t(n));
  Decoder dec;
  const int64_t step = 1000000 / c.fps;
  for (int k = 0; k < n; ++k) {
    const Frame& f = frames[size_t(k)];
    EXPECT_EQ(f.sequence, uint64_t(k));
    EXPECT_FALSE(f.corrupt);
    // Display order, µs from the stream's pts: one frame interval apart (±1 µs of rounding).
    if (k > 0) {
      EXPECT_NEAR(f.timestamp_us - frames[size_t(k - 1)].timestamp_us, step, 1) << k;
    }
    cv::Mat bgr, gray;
    ASSERT_TRUE(dec.to_bgr(f, &bgr).ok());
    ASSERT_TRUE(dec.to_gray(f, &gray).ok());
    EXPECT_NEAR(square_x(gray), 8 + 4 * k + 5.5, 1.0) << c.name << " frame " << k;
    const cv::Scalar bg = cv::mean(bgr(cv::Rect(0, 50, kW, 14)));
    EXPECT_NEAR(bg[1], 40, 8) << c.name;
    if (c.colour) {
      const cv::Scalar stripe = cv::mean(bgr(cv::Rect(0, 2, kW, 8)));
      EXPECT_GT(stripe[2], 180) << c.name << ": red stripe is not red (channel order?)";
      EXPECT_LT(stripe[0], 60) << c.name;
      EXPECT_LT(stripe[1], 60) << c.name;
    }
  }
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(
    Containers, VideoFileSource,
    ::testing::Values(ClipCase{"clip.mp4", "mpeg4", AV_PIX_FMT_YUV420P, 25, 2, true},
                      ClipCase{"clip.avi", "mpeg4", AV_PIX_FMT_YUV420P, 25, 0, true},
                      ClipCase{"clip.mpg", "mpeg1video", AV_PIX_FMT_YUV420P, 25, 2, true},
                      ClipCase{"clip.gif", "gif", AV_PIX_FMT_GRAY8, 10, 0, false}),
    [](const ::testing::TestParamInfo<ClipCase>& i) {
      std::string s = i.param.name;
      return s.substr(s.find('.') + 1);
    });

TEST(VideoFileSource, PacedReplayFollowsTheTimestamps) {
  const std::string path = (temp_dir() / "paced.mp4").string();
  ASSERT_EQ(write_clip(path, "mpeg4", AV_PIX_FMT_YUV420P, 25, 8, 0), "");
  SourceOptions opt;
  opt.paced = true;
  const auto t0 = std::chrono::steady_clock::now();
  Status end;
  std::vector<Frame> frames = read_all("file:" + path, opt, &end);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(end.is_end()) << end.message;
  ASSERT_EQ(frames.size(), 8u);
  EXPECT_GE(s, 7 * 0.040 * 0.95);  // 7 intervals of 40 ms between the first and the last
  EXPECT_LT(s, 2.0);
  fs::remove(path);
}

TEST(VideoFileSource, LoopKeepsSequencesAndTimestampsIncreasing) {
  const std::string path = (temp_dir() / "loop.avi").string();
  ASSERT_EQ(write_clip(path, "mpeg4", AV_PIX_FMT_YUV420P, 25, 5, 0), "");
  SourceOptions opt;
  opt.loop = true;
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_source("file:" + path, opt, &src).ok());
  ASSERT_TRUE(src->start().ok());
  Frame f;
  cv::Mat gray;
  for (int i = 0; i < 13; ++i) {
    Status s = src->next(&f, 1000);
    ASSERT_TRUE(s.ok()) << s.message;
    EXPECT_EQ(f.sequence, uint64_t(i));
    EXPECT_EQ(f.timestamp_us, int64_t(i) * 40000);  // a pass starts one interval after the last
    ASSERT_TRUE(Decoder().to_gray(f, &gray).ok());
    EXPECT_NEAR(square_x(gray), 8 + 4 * (i % 5) + 5.5, 1.0) << i;
  }
  fs::remove(path);
}

TEST(VideoFileSource, ErrorsNameTheFile) {
  const fs::path dir = temp_dir();
  std::unique_ptr<FrameSource> src;
  // Not a video at all, whatever its name says.
  const std::string text = (dir / "notes.mp4").string();
  std::ofstream(text) << "these are notes, not a video\n";
  Status s = open_source("file:" + text, {}, &src);
  EXPECT_EQ(s.code, Status::kBadInput) << s.message;
  EXPECT_NE(s.message.find(text), std::string::npos) << s.message;
  // Missing.
  const std::string missing = (dir / "missing.mp4").string();
  s = open_source("file:" + missing, {}, &src);
  EXPECT_EQ(s.code, ENOENT) << s.message;
  EXPECT_NE(s.message.find(missing), std::string::npos) << s.message;
  // Sound only: a valid WAV (0.1 s of silence) has no video stream.
  const std::string wav = (dir / "silence.wav").string();
  {
    std::ofstream w(wav, std::ios::binary);
    auto u32 = [&](uint32_t v) { w.write(reinterpret_cast<const char*>(&v), 4); };
    auto u16 = [&](uint16_t v) { w.write(reinterpret_cast<const char*>(&v), 2); };
    const uint32_t samples = 800, bytes = samples * 2;
    w.write("RIFF", 4);
    u32(36 + bytes);
    w.write("WAVEfmt ", 8);
    u32(16);
    u16(1);      // PCM
    u16(1);      // mono
    u32(8000);   // Hz
    u32(16000);  // bytes per second
    u16(2);
    u16(16);
    w.write("data", 4);
    u32(bytes);
    w.write(std::string(bytes, '\0').data(), bytes);
  }
  s = open_source("file:" + wav, {}, &src);
  EXPECT_EQ(s.code, Status::kBadInput) << s.message;
  EXPECT_NE(s.message.find(wav), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("no video stream"), std::string::npos) << s.message;
  fs::remove_all(dir);
}

// The real H.264 webcam clip (400×300, 25 fps, 30.6 s) when ../shared/realdata is present.
TEST(VideoFileSource, RealH264WebcamClip) {
  const std::string path = "/work/shared/realdata/webcam_speech/cap13_edit2.mp4";
  if (!fs::exists(path)) GTEST_SKIP() << path << " absent";
  // Streamed, not kept: 765 decoded frames would be 275 MB.
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_source("file:" + path, {}, &src).ok());
  const SourceInfo info = src->info();
  EXPECT_EQ(info.width, 400);
  EXPECT_EQ(info.height, 300);
  EXPECT_NE(info.description.find("h264"), std::string::npos) << info.description;
  ASSERT_TRUE(src->start().ok());
  Frame f, prev;
  cv::Mat bgr;
  uint64_t n = 0;
  Status s;
  while ((s = src->next(&f, 1000)).ok()) {
    if (n > 0) {
      ASSERT_EQ(f.timestamp_us - prev.timestamp_us, 40000) << n;
      ASSERT_EQ(f.sequence, n);
    }
    if (n == 100) {
      ASSERT_TRUE(Decoder().to_bgr(f, &bgr).ok());
    }
    prev.timestamp_us = f.timestamp_us;
    ++n;
  }
  EXPECT_TRUE(s.is_end()) << s.message;
  EXPECT_EQ(n, 765u);  // 30.6 s at 25 fps
  ASSERT_FALSE(bgr.empty());
  double lo = 0, hi = 0;
  cv::minMaxLoc(bgr.reshape(1), &lo, &hi);
  EXPECT_GT(hi - lo, 100);  // a picture, not a flat grey
}

}  // namespace
}  // namespace mother::capture
