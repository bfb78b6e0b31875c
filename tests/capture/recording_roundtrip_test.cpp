// Recording round trips: every format, exact payload/timestamp/sequence/corrupt, tags, ffprobe,
// other video files, and the replay source.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>

extern "C" {
#include <libavutil/crc.h>
}

#include "capture/libav_util.hpp"
#include "capture/recording.hpp"
#include "capture/test_pattern.hpp"

namespace mother::capture {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "rec_rt_" + std::to_string(::getpid()) + "_" + name;
}

// Frames from the pattern source, with timestamps jittered to odd microseconds (Matroska keeps
// only milliseconds in its blocks: the frame record must carry the rest).
std::vector<Frame> pattern_frames(uint32_t fourcc, int w, int h, const std::string& args,
                                  SourceInfo* info) {
  SourceOptions opt;
  opt.fourcc = fourcc;
  opt.width = w;
  opt.height = h;
  opt.fps = 30;
  std::unique_ptr<FrameSource> src;
  EXPECT_TRUE(open_pattern_source(args, opt, &src).ok());
  EXPECT_TRUE(src->start().ok());
  std::vector<Frame> frames;
  Frame f;
  while (src->next(&f, 100).ok()) {
    f.timestamp_us += int64_t(frames.size() * 7 % 13);
    frames.push_back(f);
  }
  *info = src->info();
  return frames;
}

void write_all(const std::string& path, const SourceInfo& info, const std::vector<Frame>& frames) {
  RecordingWriter w;
  ASSERT_TRUE(w.open(path, info).ok());
  for (const Frame& f : frames) ASSERT_TRUE(w.write(f).ok());
  EXPECT_EQ(w.frames_written(), frames.size());
  ASSERT_TRUE(w.close().ok());
  EXPECT_TRUE(w.close().ok());  // twice is fine
}

void expect_same(const std::vector<Frame>& a, const std::vector<Frame>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(a[i].sequence, b[i].sequence);
    EXPECT_EQ(a[i].timestamp_us, b[i].timestamp_us);
    EXPECT_EQ(a[i].corrupt, b[i].corrupt);
    EXPECT_EQ(a[i].fourcc, b[i].fourcc);
    EXPECT_EQ(a[i].width, b[i].width);
    EXPECT_EQ(a[i].height, b[i].height);
    EXPECT_TRUE(a[i].payload == b[i].payload);
  }
}

std::vector<Frame> read_all(const std::string& path, Status* end) {
  RecordingReader r;
  Status s = r.open(path);
  EXPECT_TRUE(s.ok()) << s.message;
  std::vector<Frame> out;
  Frame f;
  while ((s = r.read(&f)).ok()) out.push_back(f);
  *end = s;
  return out;
}

class RoundTrip : public ::testing::TestWithParam<uint32_t> {};

TEST_P(RoundTrip, PayloadTimestampsSequenceCorruptAndTagsSurvive) {
  SourceInfo info;
  auto frames = pattern_frames(GetParam(), 160, 120, "frames=12,drop=3:4:9,corrupt=6", &info);
  ASSERT_EQ(frames.size(), 12u);
  info.tags["exposure_time_absolute"] = "156";
  info.tags["card"] = "Fancy Cam: 1080p";
  std::string path = temp_path(fourcc_to_string(GetParam()) + ".mkv");
  write_all(path, info, frames);

  RecordingReader r;
  ASSERT_TRUE(r.open(path).ok());
  EXPECT_EQ(r.info().kind, "file");
  EXPECT_EQ(r.info().fourcc, GetParam());
  EXPECT_EQ(r.info().width, 160);
  EXPECT_EQ(r.info().height, 120);
  EXPECT_NEAR(r.info().fps, 30.0, 1.5);
  EXPECT_EQ(r.info().tags.at("exposure_time_absolute"), "156");
  EXPECT_EQ(r.info().tags.at("card"), "Fancy Cam: 1080p");
  EXPECT_NE(r.info().description.find(info.name), std::string::npos);
  Status end;
  expect_same(frames, read_all(path, &end));
  EXPECT_TRUE(end.is_end()) << end.message;

  // rewind() starts over.
  Frame f;
  ASSERT_TRUE(r.read(&f).ok());
  ASSERT_TRUE(r.read(&f).ok());
  ASSERT_TRUE(r.rewind().ok());
  ASSERT_TRUE(r.read(&f).ok());
  EXPECT_EQ(f.sequence, frames[0].sequence);
  EXPECT_TRUE(f.payload == frames[0].payload);

  RecordingSummary sum;
  ASSERT_TRUE(summarize_recording(path, &sum).ok());
  EXPECT_EQ(sum.frames, 12u);
  EXPECT_EQ(sum.gaps, 2u);  // 3,4 and 9 dropped
  EXPECT_EQ(sum.missing, 3u);
  EXPECT_EQ(sum.corrupt, 1u);
  EXPECT_EQ(sum.fourcc, GetParam());
  EXPECT_EQ(sum.name, info.name);
  double span = (frames.back().timestamp_us - frames.front().timestamp_us) * 1e-6;
  EXPECT_NEAR(sum.mean_fps, 11 / span, 1e-9);
  EXPECT_NEAR(sum.duration_s, span + span / 11, 1e-9);
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(kFourccMJPG, kFourccYUYV, kFourccNV12, kFourccGREY,
                                           kFourccBGR3),
                         [](const auto& p) { return fourcc_to_string(p.param); });

TEST(RecordingFormat, Crc32IsTheStandardOne) {
  const char* check = "123456789";
  EXPECT_EQ(libav::crc32(reinterpret_cast<const uint8_t*>(check), 9), 0xCBF43926u);
  std::vector<uint8_t> big(1000003);
  for (size_t i = 0; i < big.size(); ++i) big[i] = uint8_t(i * 2654435761u >> 13);
  const AVCRC* table = av_crc_get_table(AV_CRC_32_IEEE_LE);
  EXPECT_EQ(libav::crc32(big.data(), big.size()),
            av_crc(table, 0xffffffffu, big.data(), big.size()) ^ 0xffffffffu);
}

TEST(RecordingWriter, NonIncreasingTimestampsAreBumpedAndCounted) {
  SourceInfo info;
  auto frames = pattern_frames(kFourccGREY, 32, 24, "frames=4", &info);
  frames[2].timestamp_us = frames[1].timestamp_us;       // equal
  frames[3].timestamp_us = frames[1].timestamp_us - 50;  // backwards
  std::string path = temp_path("bump.mkv");
  RecordingWriter w;
  ASSERT_TRUE(w.open(path, info).ok());
  for (const Frame& f : frames) ASSERT_TRUE(w.write(f).ok());
  EXPECT_EQ(w.stats().timestamps_adjusted, 2u);
  ASSERT_TRUE(w.close().ok());
  Status end;
  auto back = read_all(path, &end);
  ASSERT_EQ(back.size(), 4u);
  EXPECT_EQ(back[2].timestamp_us, frames[1].timestamp_us + 1);
  EXPECT_EQ(back[3].timestamp_us, frames[1].timestamp_us + 2);
  std::remove(path.c_str());
}

TEST(RecordingWriter, RefusesOtherFormatsAndSizes) {
  SourceInfo info;
  auto frames = pattern_frames(kFourccYUYV, 32, 24, "frames=1", &info);
  std::string path = temp_path("refuse.mkv");
  RecordingWriter w;
  ASSERT_TRUE(w.open(path, info).ok());
  Frame f = frames[0];
  f.width = 64;
  Status s = w.write(f);
  EXPECT_EQ(s.code, EINVAL);
  EXPECT_NE(s.message.find(path), std::string::npos);
  EXPECT_TRUE(w.write(frames[0]).ok());
  EXPECT_TRUE(w.close().ok());
  std::remove(path.c_str());

  SourceInfo bad = info;
  bad.fourcc = make_fourcc('H', '2', '6', '4');
  EXPECT_EQ(w.open(path, bad).code, Status::kUnsupported);
  EXPECT_EQ(w.open("/nonexistent-dir/x.mkv", info).code, ENOENT);
}

TEST(RecordingReader, MissingFileAndNonVideoFile) {
  RecordingReader r;
  Status s = r.open("/nonexistent/rec.mkv");
  EXPECT_EQ(s.code, ENOENT);
  EXPECT_EQ(s.exit_code(), 2);
  EXPECT_NE(s.message.find("/nonexistent/rec.mkv"), std::string::npos);

  std::string text = temp_path("notes.mkv");
  std::ofstream(text) << "these are not the frames you are looking for\n";
  s = r.open(text);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_EQ(s.exit_code(), 2);
  EXPECT_NE(s.message.find(text), std::string::npos);
  std::remove(text.c_str());
}

std::string lower_copy(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool have_tool(const char* tool) {
  return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0;
}

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

TEST(RecordingWriter, FfprobeReadsCodecSizeAndFrameCount) {
  if (!have_tool("ffprobe")) GTEST_SKIP() << "ffprobe not installed";
  for (uint32_t fourcc : {kFourccMJPG, kFourccYUYV, kFourccNV12}) {
    SourceInfo info;
    auto frames = pattern_frames(fourcc, 160, 120, "frames=9", &info);
    std::string path = temp_path("probe_" + fourcc_to_string(fourcc) + ".mkv");
    write_all(path, info, frames);
    std::string out =
        run("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
            "stream=codec_name,width,height,pix_fmt,nb_read_frames -of "
            "default=noprint_wrappers=1 '" +
            path + "'");
    SCOPED_TRACE(out);
    EXPECT_NE(out.find(fourcc == kFourccMJPG ? "codec_name=mjpeg" : "codec_name=rawvideo"),
              std::string::npos);
    EXPECT_NE(out.find("width=160"), std::string::npos);
    EXPECT_NE(out.find("height=120"), std::string::npos);
    EXPECT_NE(out.find("nb_read_frames=9"), std::string::npos);
    if (fourcc == kFourccYUYV) {
      EXPECT_NE(out.find("pix_fmt=yuyv422"), std::string::npos);
    }
    if (fourcc == kFourccNV12) {
      EXPECT_NE(out.find("pix_fmt=nv12"), std::string::npos);
    }
    std::string tags =
        run("ffprobe -v error -show_entries format_tags -of "
            "default=noprint_wrappers=1 '" +
            path + "'");
    EXPECT_NE(lower_copy(tags).find("mother_fourcc=" + lower_copy(fourcc_to_string(fourcc))),
              std::string::npos)
        << tags;
    std::remove(path.c_str());
  }
}

TEST(RecordingReader, ReadsOtherVideoFilesAsBgrFrames) {
  if (!have_tool("ffmpeg")) GTEST_SKIP() << "ffmpeg not installed";
  std::string path = temp_path("testsrc.avi");
  ASSERT_EQ(std::system(("ffmpeg -v error -y -f lavfi -i testsrc=size=96x64:rate=10 -frames:v 7 "
                         "-c:v mpeg4 '" +
                         path + "'")
                            .c_str()),
            0);
  RecordingReader r;
  Status s = r.open(path);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(r.info().fourcc, kFourccBGR3);
  EXPECT_EQ(r.info().width, 96);
  EXPECT_NEAR(r.info().fps, 10, 0.01);
  Frame f;
  std::vector<Frame> frames;
  while ((s = r.read(&f)).ok()) frames.push_back(f);
  EXPECT_TRUE(s.is_end()) << s.message;
  ASSERT_EQ(frames.size(), 7u);
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].sequence, i);
    EXPECT_EQ(frames[i].timestamp_us, int64_t(i) * 100000);
    EXPECT_EQ(frames[i].payload.size(), 96u * 64 * 3);
    EXPECT_EQ(frames[i].stride, 96 * 3);
  }
  std::remove(path.c_str());
}

TEST(ReplaySource, AsapLoopKeepsSequencesAndTimestampsIncreasing) {
  SourceInfo info;
  auto frames = pattern_frames(kFourccMJPG, 64, 48, "frames=5,drop=2", &info);
  std::string path = temp_path("loop.mkv");
  write_all(path, info, frames);
  SourceOptions opt;
  opt.loop = true;
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_replay_source(path, opt, &src).ok());
  EXPECT_EQ(src->info().kind, "file");
  EXPECT_EQ(src->info().name, path);
  EXPECT_EQ(src->info().tags.at("pattern"), "frames=5,drop=2");
  ASSERT_TRUE(src->start().ok());
  Frame f;
  std::vector<Frame> got;
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(src->next(&f, 100).ok());
    got.push_back(f);
  }
  for (size_t i = 1; i < got.size(); ++i) {
    EXPECT_GT(got[i].sequence, got[i - 1].sequence);
    EXPECT_GT(got[i].timestamp_us, got[i - 1].timestamp_us);
    EXPECT_TRUE(got[i].payload == frames[i % 5].payload);
  }
  EXPECT_EQ(got[5].sequence, got[4].sequence + 1);  // seamless: no fake gap at the loop
  EXPECT_EQ(src->stats().delivered, 12u);
  EXPECT_EQ(src->stats().driver_dropped, 2u);  // the recorded gap, once per pass (2 passes)

  opt.loop = false;
  ASSERT_TRUE(open_replay_source(path, opt, &src).ok());
  ASSERT_TRUE(src->start().ok());
  int n = 0;
  Status s;
  while ((s = src->next(&f, 100)).ok()) ++n;
  EXPECT_EQ(n, 5);
  EXPECT_TRUE(s.is_end());
  std::remove(path.c_str());
}

TEST(ReplaySource, PacedFollowsRecordedTimestamps) {
  SourceInfo info;
  info.fourcc = kFourccGREY;
  info.width = 8;
  info.height = 8;
  info.fps = 50;
  std::string path = temp_path("paced.mkv");
  RecordingWriter w;
  ASSERT_TRUE(w.open(path, info).ok());
  for (int i = 0; i < 6; ++i) {
    Frame f;
    f.sequence = i;
    f.timestamp_us = 5000000 + i * 20000;  // 20 ms apart: 100 ms in all
    f.fourcc = kFourccGREY;
    f.width = f.height = 8;
    f.payload.assign(64, uint8_t(i));
    ASSERT_TRUE(w.write(f).ok());
  }
  ASSERT_TRUE(w.close().ok());
  SourceOptions opt;
  opt.paced = true;
  std::unique_ptr<FrameSource> src;
  ASSERT_TRUE(open_replay_source(path, opt, &src).ok());
  ASSERT_TRUE(src->start().ok());
  Frame f;
  auto t0 = std::chrono::steady_clock::now();
  int n = 0, timeouts = 0;
  Status s;
  while ((s = src->next(&f, 5)).ok() || s.is_timeout()) {
    if (s.ok())
      ++n;
    else
      ++timeouts;
  }
  double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(s.is_end());
  EXPECT_EQ(n, 6);
  EXPECT_GT(timeouts, 0);  // a 5 ms timeout is shorter than the 20 ms frame interval
  EXPECT_GE(ms, 95.0);
  EXPECT_LT(ms, 1000.0);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace mother::capture
