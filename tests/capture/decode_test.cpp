// Decoder: each format against an OpenCV reference, strides, corrupt/truncated input refused.
#include "capture/decode.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/test_pattern.hpp"

namespace mother::capture {
namespace {

Frame pattern_frame(uint32_t fourcc, int w = 64, int h = 48) {
  SourceOptions opt;
  opt.fourcc = fourcc;
  opt.width = w;
  opt.height = h;
  std::unique_ptr<FrameSource> src;
  EXPECT_TRUE(open_pattern_source("", opt, &src).ok());
  EXPECT_TRUE(src->start().ok());
  Frame f;
  EXPECT_TRUE(src->next(&f, 100).ok());
  return f;
}

double max_diff(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.type(), b.type());
  if (a.size() != b.size() || a.type() != b.type()) return 1e9;
  return cv::norm(a, b, cv::NORM_INF);
}

// Copies the payload into rows of `stride` bytes (padding filled with 0xEE).
Frame with_stride(const Frame& f, int stride) {
  Frame g = f;
  int row = default_stride(f.fourcc, f.width);
  int rows = f.fourcc == kFourccNV12 ? f.height * 3 / 2 : f.height;
  g.stride = stride;
  g.payload.assign(size_t(stride) * rows, 0xEE);
  for (int r = 0; r < rows; ++r)
    std::copy_n(f.payload.data() + size_t(r) * row, row, g.payload.data() + size_t(r) * stride);
  return g;
}

// YUYV and NV12 carry BT.601 limited-range luma (16..235); to_gray returns full-range grey, as
// JPEG's luma and to_bgr's conversions are, so one scene gives the same grey levels in every
// format (calib/ linearises them with the sRGB curve: limited-range grey read as full range had
// shrunk the tags' black squares by 0.026 px on a YUYV render and moved the principal point).
void expect_full_range_luma(const cv::Mat& y, const cv::Mat& gray, const cv::Mat& bgr) {
  ASSERT_EQ(gray.size(), y.size());
  ASSERT_EQ(gray.type(), CV_8UC1);
  int worst = 0;
  for (int r = 0; r < y.rows; ++r)
    for (int c = 0; c < y.cols; ++c) {
      const int want =
          std::clamp(int(std::lround((y.at<uint8_t>(r, c) - 16) * 255.0 / 219.0)), 0, 255);
      worst = std::max(worst, std::abs(int(gray.at<uint8_t>(r, c)) - want));
    }
  EXPECT_LE(worst, 1);
  // ... and it agrees with the grey of the BGR decode (chroma and rounding aside).
  cv::Mat bgr_gray;
  cv::cvtColor(bgr, bgr_gray, cv::COLOR_BGR2GRAY);
  EXPECT_LT(cv::norm(gray, bgr_gray, cv::NORM_L1) / double(gray.total()), 3.0);
}

TEST(Decoder, YuyvMatchesCvtColor) {
  Frame f = pattern_frame(kFourccYUYV);
  cv::Mat src(f.height, f.width, CV_8UC2, f.payload.data()), want, got, gray_want, gray;
  cv::cvtColor(src, want, cv::COLOR_YUV2BGR_YUYV);
  cv::cvtColor(src, gray_want, cv::COLOR_YUV2GRAY_YUYV);
  Decoder d;
  ASSERT_TRUE(d.to_bgr(f, &got).ok());
  EXPECT_EQ(max_diff(got, want), 0);
  ASSERT_TRUE(d.to_gray(f, &gray).ok());
  expect_full_range_luma(gray_want, gray, got);
  // Padded rows decode to the same image.
  cv::Mat padded;
  ASSERT_TRUE(d.to_bgr(with_stride(f, f.width * 2 + 24), &padded).ok());
  EXPECT_EQ(max_diff(padded, want), 0);
}

TEST(Decoder, Nv12MatchesCvtColor) {
  Frame f = pattern_frame(kFourccNV12);
  cv::Mat src(f.height * 3 / 2, f.width, CV_8UC1, f.payload.data()), want, got, gray;
  cv::cvtColor(src, want, cv::COLOR_YUV2BGR_NV12);
  Decoder d;
  ASSERT_TRUE(d.to_bgr(f, &got).ok());
  EXPECT_EQ(max_diff(got, want), 0);
  ASSERT_TRUE(d.to_gray(f, &gray).ok());
  expect_full_range_luma(src.rowRange(0, f.height), gray, got);
  cv::Mat padded;
  ASSERT_TRUE(d.to_bgr(with_stride(f, f.width + 16), &padded).ok());
  EXPECT_EQ(max_diff(padded, want), 0);
}

TEST(Decoder, MjpegMatchesImdecodeAndLooksLikeThePattern) {
  Frame f = pattern_frame(kFourccMJPG, 160, 120);
  cv::Mat want = cv::imdecode(f.payload, cv::IMREAD_COLOR), got, gray;
  Decoder d;
  ASSERT_TRUE(d.to_bgr(f, &got).ok());
  EXPECT_EQ(max_diff(got, want), 0);
  ASSERT_TRUE(d.to_gray(f, &gray).ok());
  EXPECT_EQ(max_diff(gray, cv::imdecode(f.payload, cv::IMREAD_GRAYSCALE)), 0);
  // The same frame as BGR3: a q85 JPEG stays close to the pixels it encoded.
  Frame raw = pattern_frame(kFourccBGR3, 160, 120);
  cv::Mat ref;
  ASSERT_TRUE(d.to_bgr(raw, &ref).ok());
  EXPECT_LT(cv::norm(got, ref, cv::NORM_L1) / double(ref.total() * 3), 8.0);
  // Output buffer reused for the same size.
  const uint8_t* before = got.data;
  ASSERT_TRUE(d.to_bgr(f, &got).ok());
  EXPECT_EQ(got.data, before);
}

TEST(Decoder, BgrAndGreyCopyAndConvert) {
  Frame b = pattern_frame(kFourccBGR3);
  cv::Mat src(b.height, b.width, CV_8UC3, b.payload.data()), got, gray, want_gray;
  Decoder d;
  ASSERT_TRUE(d.to_bgr(b, &got).ok());
  EXPECT_EQ(max_diff(got, src), 0);
  ASSERT_TRUE(d.to_gray(b, &gray).ok());
  cv::cvtColor(src, want_gray, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(max_diff(gray, want_gray), 0);
  cv::Mat padded;
  ASSERT_TRUE(d.to_bgr(with_stride(b, b.width * 3 + 5), &padded).ok());
  EXPECT_EQ(max_diff(padded, src), 0);

  Frame g = pattern_frame(kFourccGREY);
  cv::Mat gsrc(g.height, g.width, CV_8UC1, g.payload.data()), gbgr, want_bgr;
  ASSERT_TRUE(d.to_gray(g, &gray).ok());
  EXPECT_EQ(max_diff(gray, gsrc), 0);
  ASSERT_TRUE(d.to_bgr(g, &gbgr).ok());
  cv::cvtColor(gsrc, want_bgr, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(max_diff(gbgr, want_bgr), 0);
}

TEST(Decoder, RefusesCorruptAndTruncatedInput) {
  Decoder d;
  cv::Mat out;
  Frame f = pattern_frame(kFourccMJPG);
  Frame cut = f;
  cut.payload.resize(f.payload.size() * 2 / 3);
  Status s = d.to_bgr(cut, &out);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("EOI"), std::string::npos) << s.message;
  EXPECT_EQ(d.to_gray(cut, &out).code, Status::kBadInput);

  Frame no_soi = f;
  no_soi.payload[0] = 0;
  EXPECT_EQ(d.to_bgr(no_soi, &out).code, Status::kBadInput);

  Frame garbage = f;  // SOI and EOI, nothing decodable between
  std::fill(garbage.payload.begin() + 2, garbage.payload.end() - 2, uint8_t(0x11));
  EXPECT_EQ(d.to_bgr(garbage, &out).code, Status::kBadInput);

  Frame padded = f;  // zeros after the EOI (some cameras do this) are fine
  padded.payload.resize(f.payload.size() + 100, 0);
  EXPECT_TRUE(d.to_bgr(padded, &out).ok());

  Frame flagged = f;
  flagged.corrupt = true;
  s = d.to_bgr(flagged, &out);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("corrupt"), std::string::npos);

  Frame short_yuyv = pattern_frame(kFourccYUYV);
  short_yuyv.payload.resize(short_yuyv.payload.size() - 1);
  s = d.to_bgr(short_yuyv, &out);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("bytes"), std::string::npos);

  Frame small_stride = pattern_frame(kFourccYUYV);
  small_stride.stride = 10;
  EXPECT_EQ(d.to_gray(small_stride, &out).code, Status::kBadInput);
}

}  // namespace
}  // namespace mother::capture
