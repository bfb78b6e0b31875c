// The synthetic test-pattern camera.
#include "capture/test_pattern.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "capture/decode.hpp"

namespace mother::capture {
namespace {

std::unique_ptr<FrameSource> open_pattern(const std::string& args, SourceOptions opt = {}) {
  std::unique_ptr<FrameSource> src;
  Status s = open_pattern_source(args, opt, &src);
  EXPECT_TRUE(s.ok()) << s.message;
  if (src) {
    EXPECT_TRUE(src->start().ok());
  }
  return src;
}

TEST(PatternSource, DefaultsAndDeterministicTimestamps) {
  auto src = open_pattern("frames=3");
  ASSERT_TRUE(src);
  EXPECT_EQ(src->info().kind, "pattern");
  EXPECT_EQ(src->info().fourcc, kFourccMJPG);
  EXPECT_EQ(src->info().width, 640);
  EXPECT_EQ(src->info().height, 480);
  EXPECT_EQ(src->info().fps, 25);
  Frame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(src->next(&f, 100).ok());
    EXPECT_EQ(f.sequence, uint64_t(i));
    EXPECT_EQ(f.timestamp_us, 1000000 + i * 40000);
    EXPECT_EQ(f.fourcc, kFourccMJPG);
  }
  EXPECT_TRUE(src->next(&f, 100).is_end());
  EXPECT_EQ(src->stats().delivered, 3u);
}

TEST(PatternSource, SameBytesEveryRunAndFramesDiffer) {
  SourceOptions opt;
  opt.fourcc = kFourccYUYV;
  opt.width = 64;
  opt.height = 48;
  auto a = open_pattern("", opt), b = open_pattern("", opt);
  Frame fa, fb, fa2;
  ASSERT_TRUE(a->next(&fa, 100).ok());
  ASSERT_TRUE(b->next(&fb, 100).ok());
  EXPECT_TRUE(fa.payload == fb.payload);
  EXPECT_EQ(fa.payload.size(), 64u * 48 * 2);
  EXPECT_EQ(fa.stride, 128);
  ASSERT_TRUE(a->next(&fa2, 100).ok());
  EXPECT_FALSE(fa.payload == fa2.payload);  // the box moved, the counter changed
}

TEST(PatternSource, EveryFormatDecodesToTheSamePicture) {
  Decoder d;
  cv::Mat ref;
  for (uint32_t fourcc : {kFourccBGR3, kFourccMJPG, kFourccYUYV, kFourccNV12, kFourccGREY}) {
    SourceOptions opt;
    opt.fourcc = fourcc;
    opt.width = 160;
    opt.height = 120;
    auto src = open_pattern("", opt);
    Frame f;
    ASSERT_TRUE(src->next(&f, 100).ok());
    EXPECT_EQ(f.width, 160);
    cv::Mat bgr;
    ASSERT_TRUE(d.to_bgr(f, &bgr).ok()) << fourcc_to_string(fourcc);
    if (ref.empty()) {
      ref = bgr.clone();
      // Colour bars: top-left white, top-right black... the last bar is black, the first white.
      EXPECT_GT(cv::mean(ref(cv::Rect(2, 2, 10, 10)))[0], 240);
      EXPECT_LT(cv::mean(ref(cv::Rect(150, 2, 8, 10)))[0], 15);
      continue;
    }
    cv::Mat a = ref, b = bgr;
    if (fourcc == kFourccGREY) {
      cv::cvtColor(ref, a, cv::COLOR_BGR2GRAY);
      cv::cvtColor(bgr, b, cv::COLOR_BGR2GRAY);
    }
    double mean_abs = cv::norm(a, b, cv::NORM_L1) / double(a.total() * a.channels());
    EXPECT_LT(mean_abs, 8.0) << fourcc_to_string(fourcc);
  }
}

TEST(PatternSource, DropsAndCorruptFrames) {
  SourceOptions opt;
  opt.width = 64;
  opt.height = 48;
  auto src = open_pattern("frames=5&drop=1:2,corrupt=4", opt);
  std::vector<uint64_t> seqs;
  Frame f;
  Decoder d;
  cv::Mat bgr;
  while (src->next(&f, 100).ok()) {
    seqs.push_back(f.sequence);
    EXPECT_EQ(f.timestamp_us, 1000000 + int64_t(f.sequence) * 40000);
    EXPECT_EQ(f.corrupt, f.sequence == 4);
    if (f.corrupt) {
      f.corrupt = false;  // the payload itself is truncated too
      EXPECT_EQ(d.to_bgr(f, &bgr).code, Status::kBadInput);
    }
  }
  EXPECT_EQ(seqs, (std::vector<uint64_t>{0, 3, 4, 5, 6}));
  EXPECT_EQ(src->stats().driver_dropped, 2u);
  EXPECT_EQ(src->stats().corrupt, 1u);
}

TEST(PatternSource, BadArgumentsNameTheKey) {
  std::unique_ptr<FrameSource> src;
  Status s = open_pattern_source("frames=abc", {}, &src);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("frames=abc"), std::string::npos);
  s = open_pattern_source("colour=red", {}, &src);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("colour"), std::string::npos);
  SourceOptions odd;
  odd.fourcc = kFourccNV12;
  odd.width = 63;
  odd.height = 48;
  EXPECT_EQ(open_pattern_source("", odd, &src).code, Status::kUnsupported);
}

TEST(PatternSource, PacedRunsInRealTime) {
  SourceOptions opt;
  opt.width = 32;
  opt.height = 24;
  opt.fps = 100;
  opt.paced = true;
  auto src = open_pattern("frames=6", opt);
  auto t0 = std::chrono::steady_clock::now();
  Frame f;
  int n = 0;
  int64_t prev = 0;
  Status s;
  while ((s = src->next(&f, 100)).ok() || s.is_timeout()) {
    if (!s.ok()) continue;
    if (n++) {
      EXPECT_GT(f.timestamp_us, prev);
    }
    prev = f.timestamp_us;
  }
  double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(n, 6);
  EXPECT_GE(ms, 45.0);  // frames 0..5 at 10 ms intervals
  EXPECT_LT(ms, 1000.0);
}

}  // namespace
}  // namespace mother::capture
