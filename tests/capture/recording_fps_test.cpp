// RecordingReader's frame rate and timestamps on files mother did not write (`mother info`,
// render::read_frames): an MPEG-1 program stream (.mpg) written here with libav's mpeg1video
// encoder (as video_source_test.cpp writes its clips), 25 fps with B-frames and a 12-frame GOP.
// Its demuxer index holds only the few keyframes it has seen, so a rate taken from the index
// read 9 fps; and the decoder's flushed last frame has no timestamp (it came out 0.8 s late).
// Now: the stream's declared rate, and a frame without a timestamp one interval after the one
// before. Mother's own recordings are read as before.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "capture/frame.hpp"
#include "capture/libav_util.hpp"
#include "capture/recording.hpp"

namespace mother::capture {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("mother_rec_fps_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

constexpr int kW = 96, kH = 64;

// Encodes n frames (a square moving right over grey) at fps with libav's `codec` into `path`
// (container by name). Returns "" or what failed.
std::string write_clip(const std::string& path, const char* codec, int fps, int n, int gop,
                       int b_frames) {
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
  cc->pix_fmt = AV_PIX_FMT_YUV420P;
  cc->time_base = {1, fps};
  cc->framerate = {fps, 1};
  cc->gop_size = gop;
  cc->max_b_frames = b_frames;
  if (oc->oformat->flags & AVFMT_GLOBALHEADER) cc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if (avcodec_open2(cc.get(), enc, nullptr) < 0) return std::string("cannot open ") + codec;
  avcodec_parameters_from_context(st->codecpar, cc.get());
  st->time_base = cc->time_base;
  if (avio_open(&oc->pb, path.c_str(), AVIO_FLAG_WRITE) < 0) return "cannot create " + path;
  std::string err;
  if (avformat_write_header(oc.get(), nullptr) < 0) err = "cannot write the header";
  libav::FramePtr fr(av_frame_alloc());
  libav::PacketPtr pkt(av_packet_alloc());
  fr->format = AV_PIX_FMT_YUV420P;
  fr->width = kW;
  fr->height = kH;
  if (err.empty() && av_frame_get_buffer(fr.get(), 0) < 0) err = "no frame buffer";
  auto drain = [&] {
    while (avcodec_receive_packet(cc.get(), pkt.get()) == 0) {
      av_packet_rescale_ts(pkt.get(), cc->time_base, st->time_base);
      pkt->stream_index = st->index;
      if (av_interleaved_write_frame(oc.get(), pkt.get()) < 0) err = "cannot write a packet";
    }
  };
  for (int k = 0; k < n && err.empty(); ++k) {
    av_frame_make_writable(fr.get());
    for (int p = 0; p < 3; ++p) {  // grey, a bright 8×8 square at x = 2k (luma only)
      const int w = p ? kW / 2 : kW, h = p ? kH / 2 : kH;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          fr->data[p][y * fr->linesize[p] + x] =
              p ? 128 : (x >= 2 * k && x < 2 * k + 8 && y >= 20 && y < 28 ? 230 : 60);
    }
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

TEST(RecordingFps, MpegProgramStreamReadsAtItsDeclaredRateWithEvenTimestamps) {
  const std::string path = (temp_dir() / "clip.mpg").string();
  const int n = 40, fps = 25;
  ASSERT_EQ(write_clip(path, "mpeg1video", fps, n, 12, 2), "");
  RecordingReader r;
  ASSERT_TRUE(r.open(path).ok());
  EXPECT_EQ(r.info().fourcc, kFourccBGR3);  // decoded
  EXPECT_NEAR(r.info().fps, fps, 0.01 * fps);
  std::vector<Frame> frames;
  Frame f;
  Status s;
  while ((s = r.read(&f)).ok()) frames.push_back(f);
  EXPECT_TRUE(s.is_end()) << s.message;
  ASSERT_EQ(frames.size(), size_t(n));
  const int64_t step = 1000000 / fps;
  for (int k = 1; k < n; ++k) {
    const Frame &a = frames[size_t(k - 1)], &b = frames[size_t(k)];
    EXPECT_EQ(b.sequence, uint64_t(k));
    // One frame interval apart, the last (flushed, no pts) one too; ±1 µs of rounding.
    EXPECT_NEAR(b.timestamp_us - a.timestamp_us, step, 1) << "frame " << k;
  }
  // `mother info`'s figures from the same reader.
  RecordingSummary sum;
  ASSERT_TRUE(summarize_recording(path, &sum).ok());
  EXPECT_EQ(sum.frames, uint64_t(n));
  EXPECT_NEAR(sum.mean_fps, fps, 0.01 * fps);
  EXPECT_NEAR(sum.duration_s, double(n) / fps, 0.01);
  fs::remove(path);
}

// Mother's recordings read as before: a recording of a source negotiated at 30 fps whose frames
// came at 20 (a camera that could not keep up) says 30 — the rate written into its stream (the
// Matroska demuxer has read no cues at open, so the index is empty there) — and every frame
// keeps its frame record's timestamp to the µs.
TEST(RecordingFps, MotherRecordingsKeepTheirIndexRate) {
  const std::string path = (temp_dir() / "rec.mkv").string();
  SourceInfo info;
  info.kind = "test";
  info.name = "pattern";
  info.fourcc = kFourccBGR3;
  info.width = 16;
  info.height = 8;
  info.stride = 48;
  info.fps = 30;
  RecordingWriter w;
  RecordingOptions ro;
  ro.bitexact = true;
  ASSERT_TRUE(w.open(path, info, ro).ok());
  const int n = 11;
  for (int k = 0; k < n; ++k) {
    Frame f;
    f.sequence = uint64_t(k);
    f.timestamp_us = 1000000 + int64_t(k) * 50000;  // 20 fps
    f.fourcc = info.fourcc;
    f.width = info.width;
    f.height = info.height;
    f.stride = info.stride;
    f.payload.assign(size_t(info.stride * info.height), uint8_t(k));
    ASSERT_TRUE(w.write(f).ok());
  }
  ASSERT_TRUE(w.close().ok());
  RecordingReader r;
  ASSERT_TRUE(r.open(path).ok());
  EXPECT_NEAR(r.info().fps, 30, 0.01);
  Frame f;
  for (int k = 0; k < n; ++k) {
    ASSERT_TRUE(r.read(&f).ok());
    EXPECT_EQ(f.timestamp_us, 1000000 + int64_t(k) * 50000);  // the frame records', to the µs
  }
  fs::remove(path);
}

}  // namespace
}  // namespace mother::capture
