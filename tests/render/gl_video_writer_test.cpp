// Tests of render::VideoWriter: write a short clip with audio, decode it back.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "capture/frame.hpp"
#include "capture/libav_util.hpp"
#include "capture/recording.hpp"
#include "render/video_writer.hpp"

namespace mother::render {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("mother_gl_video_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

cv::Mat test_frame(int i, int w, int h) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(40, 80, 160));
  cv::rectangle(m, cv::Rect(4 * i % (w - 40), 20, 40, 40), cv::Scalar(250, 250, 250), -1);
  return m;
}

struct Probe {
  int video_streams = 0, audio_streams = 0;
  std::string video_codec, audio_codec;
  int width = 0, height = 0, sample_rate = 0;
  double duration_s = 0, fps = 0;
};

Probe probe(const std::string& path) {
  Probe p;
  AVFormatContext* raw = nullptr;
  if (avformat_open_input(&raw, path.c_str(), nullptr, nullptr) < 0) return p;
  capture::libav::InputPtr in(raw);
  avformat_find_stream_info(in.get(), nullptr);
  for (unsigned i = 0; i < in->nb_streams; ++i) {
    const AVCodecParameters* par = in->streams[i]->codecpar;
    if (par->codec_type == AVMEDIA_TYPE_VIDEO) {
      ++p.video_streams;
      p.video_codec = avcodec_get_name(par->codec_id);
      p.width = par->width;
      p.height = par->height;
      p.fps = av_q2d(in->streams[i]->avg_frame_rate);
    } else if (par->codec_type == AVMEDIA_TYPE_AUDIO) {
      ++p.audio_streams;
      p.audio_codec = avcodec_get_name(par->codec_id);
      p.sample_rate = par->sample_rate;
    }
  }
  p.duration_s = in->duration > 0 ? double(in->duration) / AV_TIME_BASE : 0;
  return p;
}

TEST(VideoWriter, RoundTripWithAudio) {
  const std::string path = temp_path("clip.mp4");
  VideoOptions opt;
  opt.fps = 25;
  opt.audio_sample_rate = 22050;
  VideoWriter w;
  ASSERT_TRUE(w.open(path, 160, 120, opt).ok());
  EXPECT_TRUE(w.codec_name() == "libx264" || w.codec_name() == "mpeg4") << w.codec_name();
  // 2 s of a 440 Hz tone, given in two pieces around the frames.
  std::vector<int16_t> pcm(2 * 22050);
  for (size_t i = 0; i < pcm.size(); ++i)
    pcm[i] = int16_t(8000 * std::sin(2 * M_PI * 440 * double(i) / 22050));
  ASSERT_TRUE(w.write_audio(pcm.data(), 10000).ok());
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(w.write(test_frame(i, 160, 120)).ok()) << i;
  ASSERT_TRUE(w.write_audio(pcm.data() + 10000, pcm.size() - 10000).ok());
  base::Status s = w.close();
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(w.frames_written(), 50);
  EXPECT_EQ(w.audio_samples_written(), int64_t(pcm.size()));

  Probe p = probe(path);
  EXPECT_EQ(p.video_streams, 1);
  EXPECT_EQ(p.audio_streams, 1);
  EXPECT_EQ(p.audio_codec, "aac");
  EXPECT_EQ(p.sample_rate, 22050);
  EXPECT_EQ(p.width, 160);
  EXPECT_EQ(p.height, 120);
  EXPECT_NEAR(p.fps, 25, 0.01);
  EXPECT_NEAR(p.duration_s, 2.0, 0.1);

  // Decode the frames back: count, size, and the picture survived (the moving square).
  capture::RecordingReader r;
  ASSERT_TRUE(r.open(path).ok());
  capture::Frame f;
  int n = 0;
  double worst = 0;
  while (r.read(&f).ok()) {
    ASSERT_EQ(f.fourcc, capture::kFourccBGR3);
    ASSERT_EQ(f.width, 160);
    ASSERT_EQ(f.height, 120);
    cv::Mat got(f.height, f.width, CV_8UC3, f.payload.data(), size_t(f.stride));
    cv::Mat want = test_frame(n, 160, 120), diff;
    cv::absdiff(got, want, diff);
    worst = std::max(worst, cv::mean(diff)[0]);
    ++n;
  }
  EXPECT_EQ(n, 50);
  EXPECT_LT(worst, 6.0);  // mean absolute error per frame, grey levels
}

TEST(VideoWriter, Mpeg4WithoutAudio) {
  const std::string path = temp_path("clip.mkv");
  VideoOptions opt;
  opt.codec = "mpeg4";
  opt.fps = 10;
  VideoWriter w;
  ASSERT_TRUE(w.open(path, 64, 48, opt).ok());
  EXPECT_EQ(w.codec_name(), "mpeg4");
  for (int i = 0; i < 7; ++i) ASSERT_TRUE(w.write(test_frame(i, 64, 48)).ok());
  ASSERT_TRUE(w.close().ok());
  EXPECT_TRUE(w.close().ok());  // idempotent
  Probe p = probe(path);
  EXPECT_EQ(p.video_codec, "mpeg4");
  EXPECT_EQ(p.audio_streams, 0);
  EXPECT_NEAR(p.duration_s, 0.7, 0.11);
}

TEST(VideoWriter, ErrorsNameTheFile) {
  VideoWriter w;
  VideoOptions opt;
  base::Status s = w.open(temp_path("odd.mp4"), 63, 48, opt);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("odd.mp4"), std::string::npos) << s.message;
  s = w.open(temp_path("clip.nosuchcontainer"), 64, 48, opt);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("clip.nosuchcontainer"), std::string::npos) << s.message;
  s = w.open("/nonexistent-dir/x.mp4", 64, 48, opt);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("/nonexistent-dir/x.mp4"), std::string::npos) << s.message;
  opt.fps = 0;
  EXPECT_FALSE(w.open(temp_path("a.mp4"), 64, 48, opt).ok());

  opt = VideoOptions{};
  const std::string path = temp_path("size.mp4");
  ASSERT_TRUE(w.open(path, 64, 48, opt).ok());
  s = w.write(cv::Mat(40, 64, CV_8UC3));
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("size.mp4: frame 0"), std::string::npos) << s.message;
  int16_t pcm[4] = {};
  EXPECT_FALSE(w.write_audio(pcm, 4).ok());  // opened without audio
  EXPECT_TRUE(w.write(test_frame(0, 64, 48)).ok());
  EXPECT_TRUE(w.close().ok());
}

}  // namespace
}  // namespace mother::render
