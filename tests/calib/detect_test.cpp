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
  struct Placed {
    int id;
    int x, y;
    bool mirror;
  };
  const Placed placed[] = {
      {3, 40, 60, false}, {17, 170, 250, false}, {3, 380, 80, true}, {25, 500, 300, true}};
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

// A "photo" of printed tag 42 (8 px cells on a 160 px sheet): perspective H, uneven light,
// blur, sensor noise. `finger`: something dark over the outer part of the white ring's right side.
cv::Mat tag_photo(bool finger, cv::Mat* H_out) {
  cv::Mat patch = tag_patch(42, 8), paper(160, 160, CV_8U, cv::Scalar(255));
  patch.copyTo(paper(cv::Rect(40, 40, 80, 80)));
  if (finger) cv::rectangle(paper, cv::Rect(115, 62, 40, 18), cv::Scalar(60), cv::FILLED);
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
  *H_out = H;
  return photo;
}

TEST(Detect, WholeImagePhotoWithPerspectiveBlurAndNoise) {
  cv::Mat H;
  const cv::Mat photo = tag_photo(false, &H);
  DetectorOptions opt;
  opt.min_decision_margin = 20;
  opt.refine_gamma = 1;  // this "photo" is linear
  TagDetector det(opt);
  std::vector<TagDetection> tags = det.detect_whole(photo);
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0].id, 42);
  EXPECT_EQ(tags[0].view, TagView::kWhole);
  EXPECT_FALSE(tags[0].occluded) << tags[0].occluded_why;
  // Corner 3 (top-left of the black square) lands where the homography sends it.
  std::vector<cv::Point2f> tl{{40 - 0.5f + 8, 40 - 0.5f + 8}}, out;
  cv::perspectiveTransform(tl, out, H);
  EXPECT_NEAR(tags[0].corners[3].x, out[0].x, 1.0);
  EXPECT_NEAR(tags[0].corners[3].y, out[0].y, 1.0);
  // All four corners (patch pixel edges 8 and 72 → paper 47.5 and 111.5, pixel centres), from
  // the border's edges alone and from every edge of the tag: on this blurred, unevenly lit
  // photo the whole-tag fit is used, and its black and white levels (planes over the tag)
  // follow the light across an edge where the border fit's per-edge medians cannot (0.015 vs
  // 0.122 px, measured).
  std::vector<cv::Point2f> sq{{47.5f, 111.5f}, {111.5f, 111.5f}, {111.5f, 47.5f}, {47.5f, 47.5f}};
  std::vector<cv::Point2f> want;
  cv::perspectiveTransform(sq, want, H);
  opt.refine_grid = false;
  TagDetector border_only(opt);
  const std::vector<TagDetection> b = border_only.detect_whole(photo);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_TRUE(tags[0].grid_refined);
  EXPECT_FALSE(b[0].grid_refined);
  double ss_grid = 0, ss_border = 0;
  for (int k = 0; k < 4; ++k) {
    ss_grid += std::pow(cv::norm(tags[0].corners[k] - cv::Point2d(want[k])), 2) / 4;
    ss_border += std::pow(cv::norm(b[0].corners[k] - cv::Point2d(want[k])), 2) / 4;
  }
  std::printf("photo: corner RMS %.4f px whole tag, %.4f px border edges only\n",
              std::sqrt(ss_grid), std::sqrt(ss_border));
  EXPECT_LT(std::sqrt(ss_grid), 0.1);
  EXPECT_LT(std::sqrt(ss_grid), 0.5 * std::sqrt(ss_border));
}

// The same photo with a finger over part of the white ring: the tag still decodes, and is
// flagged partly hidden, naming the side.
TEST(Detect, PhotoOfATagPartlyCoveredIsFlagged) {
  cv::Mat H;
  DetectorOptions opt;
  opt.min_decision_margin = 20;
  opt.refine_gamma = 1;
  TagDetector det(opt);
  const std::vector<TagDetection> tags = det.detect_whole(tag_photo(true, &H));
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_TRUE(tags[0].occluded);
  EXPECT_NE(tags[0].occluded_why.find("white ring hidden along the side of corners 1-2"),
            std::string::npos)
      << tags[0].occluded_why;
}

// A tag rendered as a camera would see it (area-sampled, slightly rotated, subpixel position):
// the detected corners must not sit inside or outside the true square (a size bias turns into
// a depth bias, and from there into focal and mirror-distance errors).
TEST(Detect, CornersAreUnbiasedOnAnAntiAliasedTag) {
  const int ss = 8;  // supersampling
  cv::Mat tag = tag_patch(11, 1), big(480 * ss / 2, 640 * ss / 2, CV_8U, cv::Scalar(230));
  const double side = 40, ang = 0.2;     // black square side, px; rotation, rad
  const cv::Point2d c0(160.37, 180.81);  // centre, px (direct view)
  // Affine from tag pixel-edge coordinates (black square 1..9) to output pixel-centre coords.
  const double k = side / 8;
  cv::Matx23d A(k * std::cos(ang), -k * std::sin(ang), 0, k * std::sin(ang), k * std::cos(ang), 0);
  A(0, 2) = c0.x - (A(0, 0) * 5 + A(0, 1) * 5);
  A(1, 2) = c0.y - (A(1, 0) * 5 + A(1, 1) * 5);
  // Supersampled: output pixel-centre p ↔ big pixel-edge ss·(p + ½).
  cv::Matx23d Abig = A * ss;
  Abig(0, 2) += ss * 0.5;
  Abig(1, 2) += ss * 0.5;
  // warpAffine maps destination pixel centres: shift the edge convention by −½ on both sides.
  cv::Matx33d E(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1), F(1, 0, -0.5, 0, 1, -0.5, 0, 0, 1);
  cv::Matx33d A3(Abig(0, 0), Abig(0, 1), Abig(0, 2), Abig(1, 0), Abig(1, 1), Abig(1, 2), 0, 0, 1);
  cv::Matx33d M = F * A3 * E;
  cv::warpAffine(tag, big, cv::Mat(cv::Matx23d(M.val)), big.size(), cv::INTER_NEAREST,
                 cv::BORDER_TRANSPARENT);
  cv::Mat img;
  cv::resize(big, img, {}, 1.0 / ss, 1.0 / ss, cv::INTER_AREA);
  cv::Mat frame(480, 640, CV_8U, cv::Scalar(230));
  img.copyTo(frame(cv::Rect(0, 0, img.cols, img.rows)));
  const double xs[4] = {1, 9, 9, 1}, ys[4] = {9, 9, 1, 1};  // p[k] in tag edge coordinates
  for (int sub : {0}) {
    DetectorOptions opt;
    opt.subpix_half_window = sub;
    opt.linearize_gamma = 1;  // this render is linear (area sampling, no camera gamma)
    opt.refine_gamma = 1;
    TagDetector det(opt);
    auto tags =
        det.detect_views(frame, capture::MirrorSplit(capture::SplitGeometry::halves(640, 480)));
    ASSERT_EQ(tags.size(), 1u);
    double outward = 0, rms = 0;
    for (int q = 0; q < 4; ++q) {
      cv::Point2d e(A(0, 0) * xs[q] + A(0, 1) * ys[q] + A(0, 2),
                    A(1, 0) * xs[q] + A(1, 1) * ys[q] + A(1, 2));
      cv::Point2d err = tags[0].corners[q] - e, dir = (e - c0) / cv::norm(e - c0);
      outward += err.dot(dir) / 4;
      rms += err.dot(err) / 8;
    }
    std::printf("subpix %d: outward bias %.3f px, rms %.3f px\n", sub, outward, std::sqrt(rms));
    EXPECT_LT(std::abs(outward), 0.05);  // the default options: unbiased and accurate
    EXPECT_LT(std::sqrt(rms), 0.08);
  }
}

TEST(Detect, NothingInAnEmptyOrNoiseImage) {
  cv::Mat noise(480, 640, CV_8U);
  cv::randu(noise, 0, 255);
  TagDetector det;
  EXPECT_TRUE(
      det.detect_views(noise, capture::MirrorSplit(capture::SplitGeometry::halves(640, 480)))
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
