// Chroma restoration of MJPEG frames: the restored chroma is consistent with the stored
// coefficients, sharper than the plain decode, and small green discs' centres come out nearer
// the truth than from libjpeg's decode.
#include "model/chroma_restore.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace mother::model {
namespace {

// 4×4-supersampled green discs (radius 2.5 px, like a 5 mm bead in the mirror view) on skin,
// at sub-pixel centres `at` (pixel centres at integer + 0.5).
cv::Mat beads_image(const std::vector<cv::Point2d>& at, int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  const cv::Vec3d skin(140, 160, 200), bead(60, 140, 40);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      cv::Vec3d acc(0, 0, 0);
      for (int s = 0; s < 16; ++s) {
        const cv::Point2d p(x + (s % 4 + 0.5) / 4, y + (s / 4 + 0.5) / 4);
        bool in = false;
        for (const cv::Point2d& c : at) in |= std::hypot(p.x - c.x, p.y - c.y) < 2.5;
        acc += in ? bead : skin;
      }
      for (int i = 0; i < 3; ++i)
        img.at<cv::Vec3b>(y, x)[i] = cv::saturate_cast<uchar>(acc[i] / 16);
    }
  return img;
}

// The greenness-weighted centre of the 13×13 window around c, minus c.
cv::Point2d centroid_error(const cv::Mat& bgr, cv::Point2d c) {
  double sw = 0, sx = 0, sy = 0;
  for (int y = int(c.y) - 6; y <= int(c.y) + 6; ++y)
    for (int x = int(c.x) - 6; x <= int(c.x) + 6; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const double g = 255.0 * (p[1] - std::max(p[0], p[2])) / (p[0] + p[1] + p[2] + 30.0) + 19;
      if (g < 5) continue;
      sw += g, sx += g * (x + 0.5), sy += g * (y + 0.5);
    }
  return {sx / sw - c.x, sy / sw - c.y};
}

capture::Frame encode(const cv::Mat& img, int quality) {
  capture::Frame f;
  f.fourcc = capture::kFourccMJPG;
  f.width = img.cols, f.height = img.rows;
  cv::imencode(".jpg", img, f.payload, {cv::IMWRITE_JPEG_QUALITY, quality});
  return f;
}

std::vector<cv::Point2d> bead_grid() {
  std::vector<cv::Point2d> at;
  for (int k = 0; k < 48; ++k) {
    const double fx = k * 0.37 - std::floor(k * 0.37), fy = k * 0.61 - std::floor(k * 0.61);
    at.push_back({24 + 20 * (k % 8) + 8 * fx, 24 + 20 * (k / 8) + 8 * fy});  // all block phases
  }
  return at;
}

TEST(ChromaRestore, SmallDiscsCentresNearerTheTruthThanThePlainDecode) {
  const std::vector<cv::Point2d> at = bead_grid();
  const cv::Mat img = beads_image(at, 192, 160);
  const capture::Frame f = encode(img, 85);
  const cv::Mat plain = cv::imdecode(f.payload, cv::IMREAD_COLOR);
  capture::JpegCoefficients jc;
  ASSERT_TRUE(capture::read_jpeg_coefficients(f, &jc).ok());
  cv::Mat restored;
  restore_chroma(jc, ChromaRestoreOptions{}, &restored);
  ASSERT_EQ(restored.size(), img.size());
  ASSERT_EQ(restored.type(), CV_8UC3);
  double e_plain = 0, e_restored = 0;
  for (const cv::Point2d& c : at) {
    const cv::Point2d a = centroid_error(plain, c), b = centroid_error(restored, c);
    e_plain += a.dot(a), e_restored += b.dot(b);
  }
  e_plain = std::sqrt(e_plain / at.size()), e_restored = std::sqrt(e_restored / at.size());
  std::printf("disc centres: plain decode %.3f px RMS, restored %.3f px\n", e_plain, e_restored);
  EXPECT_LT(e_restored, 0.85 * e_plain)
      << "got restored " << e_restored << " px RMS, plain " << e_plain << " px";
  // Zero iterations is the plain (bilinear) decode: within a level or two of libjpeg's.
  ChromaRestoreOptions none;
  none.iterations = 0;
  cv::Mat bilinear, diff;
  restore_chroma(jc, none, &bilinear);
  cv::absdiff(bilinear, plain, diff);
  EXPECT_LT(cv::mean(diff)[1], 1.0);
}

TEST(ChromaRestore, RestoredChromaLiesInsideEveryQuantisationInterval) {
  const cv::Mat img = beads_image(bead_grid(), 192, 160);
  capture::JpegCoefficients jc;
  ASSERT_TRUE(capture::read_jpeg_coefficients(encode(img, 75), &jc).ok());
  cv::Mat restored;
  restore_chroma(jc, ChromaRestoreOptions{}, &restored);
  // Re-derive Cb from the restored BGR (before 8-bit rounding it is exact; after it, within a
  // level), subsample by 2×2 boxes, and check every coefficient against its interval.
  cv::Mat f32, ycc;
  restored.convertTo(f32, CV_32F);
  std::vector<cv::Mat> ch;
  cv::split(f32, ch);
  const cv::Mat cb = 128.0f - 0.168736f * ch[2] - 0.331264f * ch[1] + 0.5f * ch[0];
  cv::Mat half;
  cv::resize(cb, half, {cb.cols / 2, cb.rows / 2}, 0, 0, cv::INTER_AREA);
  const auto& c = jc.components[1];
  int outside = 0, total = 0;
  double worst = 0;
  for (int by = 0; by < c.blocks_h; ++by)
    for (int bx = 0; bx < c.blocks_w; ++bx) {
      cv::Mat F;
      cv::dct(half(cv::Rect(bx * 8, by * 8, 8, 8)) - 128.0f, F);
      for (int i = 0; i < 64; ++i) {
        const float k = c.k.at<float>(by * 8 + i / 8, bx * 8 + i % 8);
        const double off = std::abs(F.at<float>(i / 8, i % 8) / c.q[i] - k);
        worst = std::max(worst, off);
        outside += off > 0.5 + 0.15;  // rounding to 8 bits moves a coefficient a little
        ++total;
      }
    }
  EXPECT_LT(outside, total / 100) << outside << " of " << total << " coefficients outside, worst "
                                  << worst << " steps";
}

TEST(ChromaRestore, OptionsAreChecked) {
  ChromaRestoreOptions o;
  std::string why;
  EXPECT_TRUE(o.check(&why)) << why;
  o.iterations = -1;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("iterations"), std::string::npos) << why;
  o = {};
  o.guide_eps = 0;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("eps"), std::string::npos) << why;
}

}  // namespace
}  // namespace mother::model
