// Reading an MJPEG frame's quantised coefficients: the planes they decode to match libjpeg's own
// decode, the tables are the encoder's, and bad payloads are refused with the frame named.
#include "capture/jpeg_coefficients.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace mother::capture {
namespace {

// A textured test image: gradients, a few discs and rectangles of saturated colour.
cv::Mat test_image(int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(uchar(60 + x % 120), uchar(90 + (y * 2) % 100), uchar(200 - (x + y) % 90));
  cv::circle(img, {40, 30}, 6, {40, 160, 50}, -1, cv::LINE_AA);
  cv::circle(img, {90, 70}, 3, {200, 60, 40}, -1, cv::LINE_AA);
  cv::rectangle(img, {10, 60}, {30, 90}, {30, 30, 220}, -1);
  return img;
}

Frame mjpeg_frame(const cv::Mat& img, int quality) {
  Frame f;
  f.fourcc = kFourccMJPG;
  f.sequence = 7;
  f.width = img.cols, f.height = img.rows;
  cv::imencode(".jpg", img, f.payload, {cv::IMWRITE_JPEG_QUALITY, quality});
  return f;
}

TEST(JpegCoefficients, PlanesMatchLibjpegsDecode) {
  const cv::Mat img = test_image(120, 100);  // not a multiple of 16: padded planes
  const Frame f = mjpeg_frame(img, 85);
  JpegCoefficients jc;
  ASSERT_TRUE(read_jpeg_coefficients(f, &jc).ok());
  EXPECT_EQ(jc.width, 120);
  EXPECT_EQ(jc.height, 100);
  ASSERT_EQ(jc.max_h, 2);  // OpenCV (libjpeg) encodes 4:2:0
  ASSERT_EQ(jc.max_v, 2);
  const auto& yc = jc.components[0];
  EXPECT_EQ(yc.width, 120);
  EXPECT_EQ(yc.blocks_w, 15);  // whole blocks: 120 px -> 15
  EXPECT_EQ(jc.components[1].width, 60);
  EXPECT_EQ(jc.components[1].height, 50);
  EXPECT_EQ(jc.components[1].blocks_w, 8);  // 60 samples -> 8 blocks (64, past the luma)
  // The luma plane is what libjpeg decodes (its integer IDCT vs our float one: ±1 level).
  cv::Mat gray = cv::imdecode(f.payload, cv::IMREAD_GRAYSCALE), ours;
  yc.samples()(cv::Rect(0, 0, 120, 100)).convertTo(ours, CV_8U);
  cv::Mat diff;
  cv::absdiff(gray, ours, diff);
  double worst = 0;
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_LE(worst, 2) << "got a luma difference of " << worst << " levels, expected <= 2";
  // Standard tables scaled for quality 85: the luma DC step is 16 × 0.3 = 4.8 -> 5.
  EXPECT_FLOAT_EQ(yc.q[0], 5.f);
  EXPECT_GT(jc.components[1].q[63], yc.q[1]);  // chroma's high frequencies are coarser
  // Every coefficient is an integer step count.
  for (int c = 0; c < 3; ++c) {
    const cv::Mat& k = jc.components[c].k;
    for (int i = 0; i < k.rows * k.cols; i += 37)
      ASSERT_EQ(k.at<float>(i / k.cols, i % k.cols),
                std::round(k.at<float>(i / k.cols, i % k.cols)));
  }
}

TEST(JpegCoefficients, CoefficientsAreTheEncodersRoundedDct) {
  // A flat grey 16×16 image: every block's DC is (v − 128)·8 / q, the AC ones 0.
  cv::Mat img(16, 16, CV_8UC3, cv::Scalar(168, 168, 168));
  JpegCoefficients jc;
  ASSERT_TRUE(read_jpeg_coefficients(mjpeg_frame(img, 90), &jc).ok());
  const auto& y = jc.components[0];
  const float dc = (168 - 128) * 8.0f;
  EXPECT_EQ(y.k.at<float>(0, 0), std::round(dc / y.q[0]));
  EXPECT_EQ(y.k.at<float>(0, 1), 0.f);
  EXPECT_EQ(y.k.at<float>(1, 0), 0.f);
}

TEST(JpegCoefficients, RefusesWhatIsNotAJpegAndNamesTheFrame) {
  JpegCoefficients jc;
  Frame f = mjpeg_frame(test_image(32, 32), 85);
  f.fourcc = kFourccYUYV;
  Status s = read_jpeg_coefficients(f, &jc);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("frame 7"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("not an MJPEG frame"), std::string::npos) << s.message;

  f.fourcc = kFourccMJPG;
  f.payload.resize(f.payload.size() / 3);  // truncated inside the scan
  s = read_jpeg_coefficients(f, &jc);
  // libjpeg pads a truncated scan with zeros (a warning): accepted or refused, never a crash.
  if (!s.ok()) {
    EXPECT_EQ(s.code, Status::kBadInput);
  }

  f.payload.assign({0xFF, 0xD8, 0x00, 0x11, 0x22, 0x33});
  s = read_jpeg_coefficients(f, &jc);
  EXPECT_EQ(s.code, Status::kBadInput);
  EXPECT_NE(s.message.find("bad JPEG"), std::string::npos) << s.message;

  f.payload.clear();
  EXPECT_EQ(read_jpeg_coefficients(f, &jc).code, Status::kBadInput);
}

}  // namespace
}  // namespace mother::capture
