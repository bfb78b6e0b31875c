#include "capture/split.hpp"

#include <gtest/gtest.h>

#include <random>

namespace mother::capture {
namespace {

TEST(SplitGeometry, HalvesCoverTheFrame) {
  SplitGeometry g = SplitGeometry::halves(641, 480);
  EXPECT_EQ(g.direct, (PixelRect{0, 0, 320, 480}));
  EXPECT_EQ(g.mirror, (PixelRect{320, 0, 321, 480}));
  std::string why;
  EXPECT_TRUE(g.check(641, 480, &why)) << why;
}

TEST(SplitGeometry, CheckNamesTheBadRectangle) {
  SplitGeometry g = SplitGeometry::halves(640, 480);
  g.mirror.w = 400;
  std::string why;
  EXPECT_FALSE(g.check(640, 480, &why));
  EXPECT_NE(why.find("mirror"), std::string::npos) << why;
  g = SplitGeometry::halves(640, 480);
  g.direct.w = 0;
  EXPECT_FALSE(g.check(640, 480, &why));
  EXPECT_NE(why.find("direct"), std::string::npos) << why;
}

TEST(MirrorSplit, IntegerPixelsRoundTripExactly) {
  MirrorSplit split(SplitGeometry::halves(640, 480));
  for (ViewKind v : {ViewKind::kDirect, ViewKind::kMirror}) {
    const ViewMap& m = split.map(v);
    for (int y = 0; y < m.roi.h; y += 7)
      for (int x = 0; x < m.roi.w; ++x) {
        cv::Point2d full = m.to_full({double(x), double(y)});
        EXPECT_TRUE(m.roi.contains(full.x, full.y));
        cv::Point2d back = m.to_view(full);
        ASSERT_EQ(back.x, x);
        ASSERT_EQ(back.y, y);
      }
  }
}

TEST(MirrorSplit, SubpixelPointsRoundTrip) {
  SplitGeometry g;
  g.direct = {13, 7, 300, 400};
  g.mirror = {333, 21, 290, 410};
  MirrorSplit split(g);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-0.5, 289.5);
  for (int i = 0; i < 10000; ++i) {
    for (ViewKind v : {ViewKind::kDirect, ViewKind::kMirror}) {
      // Corners from detectors are sub-pixel: values on a 1/1024 grid are exact in binary.
      cv::Point2d p(std::round(u(rng) * 1024) / 1024, std::round(u(rng) * 1024) / 1024);
      cv::Point2d back = split.map(v).to_view(split.map(v).to_full(p));
      ASSERT_EQ(back.x, p.x);
      ASSERT_EQ(back.y, p.y);
      cv::Point2d q(u(rng), u(rng));  // arbitrary doubles: within rounding
      cv::Point2d back2 = split.map(v).to_view(split.map(v).to_full(q));
      ASSERT_NEAR(back2.x, q.x, 1e-12);
      ASSERT_NEAR(back2.y, q.y, 1e-12);
    }
  }
}

TEST(MirrorSplit, MirrorViewIsFlippedAndMapsBackToTheSamePixel) {
  cv::Mat full(48, 64, CV_8UC3);
  for (int y = 0; y < full.rows; ++y)
    for (int x = 0; x < full.cols; ++x) full.at<cv::Vec3b>(y, x) = cv::Vec3b(x, y, x ^ y);
  MirrorSplit split(SplitGeometry::halves(64, 48));
  cv::Mat direct, mirror;
  split.split(full, &direct, &mirror);
  ASSERT_EQ(direct.size(), cv::Size(32, 48));
  ASSERT_EQ(mirror.size(), cv::Size(32, 48));
  EXPECT_EQ(direct.data, full.data) << "direct view must be a no-copy ROI";
  for (ViewKind v : {ViewKind::kDirect, ViewKind::kMirror}) {
    const cv::Mat& img = v == ViewKind::kDirect ? direct : mirror;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        cv::Point2d f = split.map(v).to_full({double(x), double(y)});
        ASSERT_EQ(img.at<cv::Vec3b>(y, x), full.at<cv::Vec3b>(int(f.y), int(f.x)))
            << view_name(v) << " pixel " << x << "," << y;
      }
  }
  // The mirror view's left column is the frame's right column.
  EXPECT_EQ(mirror.at<cv::Vec3b>(0, 0), full.at<cv::Vec3b>(0, 63));
  // A second split reuses the mirror buffer.
  const uchar* buf = mirror.data;
  split.split(full, &direct, &mirror);
  EXPECT_EQ(mirror.data, buf);
}

TEST(MirrorSplit, UnflippedMirrorOption) {
  SplitGeometry g = SplitGeometry::halves(64, 48);
  g.flip_mirror = false;
  MirrorSplit split(g);
  EXPECT_EQ(split.map(ViewKind::kMirror).to_full({0, 0}), cv::Point2d(32, 0));
  EXPECT_EQ(split.map(ViewKind::kMirror).x_sign(), 1.0);
}

}  // namespace
}  // namespace mother::capture
