// Detection: ids and corners in both views, corner identity through the mirror flip, photos.
#include "calib/detect.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <random>

namespace mother::calib {
namespace {

// tag36h11 `id` as a (10·scale)² grey patch, nearest-neighbour scaled (black square: cells 1..8).
cv::Mat tag_patch(int id, int scale) {
  apriltag_family_t* fam = tag36h11_create();
  image_u8_t* im = apriltag_to_image(fam, id);
  cv::Mat small(im->height, im->width, CV_8U, im->buf, im->stride), big;
  cv::resize(small, big, {}, scale, scale, cv::INTER_NEAREST);
  // image_u8_destroy is not exported by Debian's libapriltag 3.3: free like it does.
  free(im->buf);
  free(im);
  tag36h11_destroy(fam);
  return big;
}

// Physical corner k (apriltag p[k]) of an unflipped patch at (x0, y0): bottom-left, bottom-right,
// top-right, top-left of the black square, pixel-centre coordinates.
cv::Point2d expected_corner(int k, double x0, double y0, int scale, bool flipped) {
  const double lo = scale - 0.5, hi = 9 * scale - 0.5;
  const double xs[4] = {lo, hi, hi, lo}, ys[4] = {hi, hi, lo, lo};
  double x = xs[k];
  if (flipped) x = (10 * scale - 1) - x;
  return {x0 + x, y0 + ys[k]};
}

TEST(Detect, FindsTagsInBothViewsWithPhysicalCornerIdentity) {
  cv::Mat frame(480, 640, CV_8U, cv::Scalar(200));
  const int s = 6;
  struct Placed { int id; int x, y; bool mirror; };
  const Placed placed[] = {{3, 40, 60, false}, {17, 170, 250, false}, {3, 380, 80, true},
                           {25, 500, 300, true}};
  for (const Placed& p : placed) {
    cv::Mat patch = tag_patch(p.id, s);
    if (p.mirror) cv::flip(patch, patch, 1);  // what a mirror shows
    patch.copyTo(frame(cv::Rect(p.x, p.y, patch.cols, patch.rows)));
  }
  DetectorOptions opt;
  std::string why;
  ASSERT_TRUE(opt.check(&why)) << why;
  TagDetector det(opt);
  capture::MirrorSplit split(capture::SplitGeometry::halves(640, 480));
  std::vector<TagDetection> tags = det.detect_views(frame, split);
  ASSERT_EQ(tags.size(), 4u);
  for (const Placed& p : placed) {
    const TagView v = p.mirror ? TagView::kMirror : TagView::kDirect;
    auto it = std::find_if(tags.begin(), tags.end(),
                           [&](const TagDetection& t) { return t.id == p.id && t.view == v; });
    ASSERT_NE(it, tags.end()) << p.id;
    EXPECT_GT(it->decision_margin, 50);
    for (int k = 0; k < 4; ++k) {
      cv::Point2d e = expected_corner(k, p.x, p.y, s, p.mirror);
      EXPECT_NEAR(it->corners[k].x, e.x, 0.3) << "id " << p.id << " corner " << k;
      EXPECT_NEAR(it->corners[k].y, e.y, 0.3) << "id " << p.id << " corner " << k;
    }
  }
}

TEST(Detect, WholeImagePhotoWithPerspectiveBlurAndNoise) {
  // A "photo" of a printed tag: perspective, uneven light, blur, sensor noise.
  cv::Mat patch = tag_patch(42, 8), paper(160, 160, CV_8U, cv::Scalar(255));
  patch.copyTo(paper(cv::Rect(40, 40, 80, 80)));
  std::vector<cv::Point2f> src{{0, 0}, {159, 0}, {159, 159}, {0, 159}};
  std::vector<cv::Point2f> dst{{210, 120}, {420, 150}, {400, 360}, {190, 330}};
  cv::Mat H = cv::getPerspectiveTransform(src, dst), photo(480, 640, CV_8U, cv::Scalar(90));
  cv::warpPerspective(paper, photo, H, photo.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  cv::Mat light(480, 640, CV_32F);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) light.at<float>(y, x) = 0.55f + 0.45f * x / 640.f;
  cv::Mat f;
  photo.convertTo(f, CV_32F);
  f = f.mul(light);
  cv::GaussianBlur(f, f, {0, 0}, 1.2);
  cv::Mat noise(480, 640, CV_32F);
  cv::randn(noise, 0, 4);
  f += noise;
  f.convertTo(photo, CV_8U);
  DetectorOptions opt;
  opt.min_decision_margin = 20;
  TagDetector det(opt);
  std::vector<TagDetection> tags = det.detect_whole(photo);
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0].id, 42);
  EXPECT_EQ(tags[0].view, TagView::kWhole);
  // Corner 3 (top-left of the black square) lands where the homography sends it.
  std::vector<cv::Point2f> tl{{40 - 0.5f + 8, 40 - 0.5f + 8}}, out;
  cv::perspectiveTransform(tl, out, H);
  EXPECT_NEAR(tags[0].corners[3].x, out[0].x, 1.0);
  EXPECT_NEAR(tags[0].corners[3].y, out[0].y, 1.0);
}

TEST(Detect, NothingInAnEmptyOrNoiseImage) {
  cv::Mat noise(480, 640, CV_8U);
  cv::randu(noise, 0, 255);
  TagDetector det;
  EXPECT_TRUE(det.detect_views(noise, capture::MirrorSplit(capture::SplitGeometry::halves(640, 480)))
                  .empty());
}

TEST(Detect, OptionsCheck) {
  DetectorOptions o;
  std::string why;
  EXPECT_TRUE(o.check(&why));
  o.quad_decimate = 0.5;
  EXPECT_FALSE(o.check(&why));
  EXPECT_NE(why.find("quad_decimate"), std::string::npos);
  o = {};
  o.max_hamming = 3;
  EXPECT_FALSE(o.check(&why));
}

}  // namespace
}  // namespace mother::calib
