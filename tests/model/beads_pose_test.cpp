// The head pose from the rigid beads' pixels (model::head_pose_from_pixels, used by
// measure_recording when MeasureOptions::pose_from_pixels) against a rigid fit of their
// triangulations, when every rigid bead's mirror centre carries its own bias (the MJPEG error of
// a bead fixed in the image); and the luma-guided chromaticity (chroma_guide_radius_px) on
// JPEG-coded small beads.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "model/measure.hpp"
#include "tests/model/fixture_util.hpp"

namespace mother::model {
namespace {

// The fixture's head pose (frame 1 of fixtures/corpus.truth.json): the face 475 mm away,
// turned so the mirror sees its profile.
Eigen::Matrix4d fixture_pose() {
  Eigen::Matrix4d T;
  T << 0.24152911, 0.96989924, -0.03097034, -119.30256, -0.12718482, 0.0, -0.99187904, 23.23942,
      -0.96202272, 0.24350662, 0.12335646, 475.18816, 0, 0, 0, 1;
  return T;
}

TEST(BeadsPose, PixelPoseShrugsOffPerBeadMirrorBiases) {
  const calib::Rig rig = test::synthetic_rig();
  const Eigen::Matrix4d T = fixture_pose();
  // The calibration's rigid beads (head frame, mm) and points where moving beads sit.
  const std::vector<Eigen::Vector3d> rigid = {
      {8.6, 24.9, 109.1}, {12.2, 4.0, 96.1}, {6.2, 46.5, 98.5}, {-22.6, 66.4, 71.5},
      {11.5, 5.6, 62.1},  {31.5, 0.0, 28.0}, {1.7, 49.1, 45.3}, {-29.0, 64.3, 38.5}};
  const std::vector<Eigen::Vector3d> probes = {
      {20, 10, -40}, {10, 40, 0}, {25, 20, -20}, {-40, 55, -30}, {5, 0, -60}};
  std::mt19937 rng(5);
  std::normal_distribution<double> direct_noise(0, 0.05), mirror_bias(0, 0.45);
  double sum_rigid = 0, sum_pixels = 0;
  int n = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector3d> tri;
    std::vector<cv::Point2d> dpx, mpx;
    for (const Eigen::Vector3d& x : rigid) {
      const calib::Rig::Projection p = rig.project(apply_transform(T, x));
      ASSERT_TRUE(p.direct_valid && p.mirror_valid);
      dpx.push_back(p.direct + cv::Point2d(direct_noise(rng), direct_noise(rng)));
      mpx.push_back(p.mirror + cv::Point2d(mirror_bias(rng), mirror_bias(rng)));
      const calib::Rig::Triangulation t = rig.triangulate(dpx.back(), mpx.back());
      ASSERT_TRUE(t.ok);
      tri.push_back(triangulate_weighted(rig, dpx.back(), mpx.back(), 0.05, t.x_in_camera));
    }
    const Eigen::Matrix4d by_rigid = fit_rigid(rigid, tri);
    const Eigen::Matrix4d by_pixels = head_pose_from_pixels(rig, by_rigid, rigid, dpx, mpx, 0.05);
    for (const Eigen::Vector3d& x : probes) {
      const Eigen::Vector3d truth = apply_transform(T, x);
      sum_rigid += (apply_transform(by_rigid, x) - truth).squaredNorm();
      sum_pixels += (apply_transform(by_pixels, x) - truth).squaredNorm();
      ++n;
    }
  }
  const double e_rigid = std::sqrt(sum_rigid / n), e_pixels = std::sqrt(sum_pixels / n);
  std::printf("head pose error at the probes: rigid fit %.3f mm, from pixels %.3f mm\n", e_rigid,
              e_pixels);
  EXPECT_GT(e_rigid, 0.15);             // the biases do move a rigid fit
  EXPECT_LT(e_pixels, 0.45 * e_rigid);  // measured 0.160 vs 0.541 mm
}

TEST(BeadsPose, PixelPoseIsExactOnExactPixels) {
  const calib::Rig rig = test::synthetic_rig();
  const Eigen::Matrix4d T = fixture_pose();
  const std::vector<Eigen::Vector3d> rigid = {{8.6, 24.9, 109.1}, {12.2, 4.0, 96.1},
                                              {6.2, 46.5, 98.5},  {-22.6, 66.4, 71.5},
                                              {11.5, 5.6, 62.1},  {31.5, 0.0, 28.0}};
  std::vector<cv::Point2d> dpx, mpx;
  for (const Eigen::Vector3d& x : rigid) {
    const calib::Rig::Projection p = rig.project(apply_transform(T, x));
    dpx.push_back(p.direct), mpx.push_back(p.mirror);
  }
  // From a start 2 mm and a degree off.
  Eigen::Matrix4d init = T;
  init.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      T.topLeftCorner<3, 3>();
  init.topRightCorner<3, 1>() += Eigen::Vector3d(1.2, -1.0, 1.2);
  const Eigen::Matrix4d fit = head_pose_from_pixels(rig, init, rigid, dpx, mpx, 0.05);
  for (const Eigen::Vector3d& x : rigid)
    EXPECT_LT((apply_transform(fit, x) - apply_transform(T, x)).norm(), 1e-3);
}

// 48 small green beads (mirror-view size: radius 2.4 px, a sphere's shading across them) on a
// textured skin, JPEG-coded at quality 85 (4:2:0): centres by the disc fit with and without the
// luma-guided chromaticity, RMS against the drawn centres.
double jpeg_bead_rms(int guide_radius, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> sub(0, 1);
  std::normal_distribution<double> grain(0, 4);
  const int S = 8;  // supersampling of the drawing
  cv::Mat big(480 * S / 4, 640 * S / 4, CV_32FC3);
  for (int y = 0; y < big.rows; ++y)
    for (int x = 0; x < big.cols; ++x)
      big.at<cv::Vec3f>(y, x) = cv::Vec3f(140 + 0.02f * x, 150, 195 - 0.02f * y);
  std::vector<cv::Point2d> truth;
  for (int i = 0; i < 48; ++i) {
    const cv::Point2d c(12 + 19 * (i % 8) + sub(rng), 12 + 19 * (i / 8) + sub(rng));
    truth.push_back(c);
    const double r = 2.4;
    for (int y = int((c.y - r - 1) * S); y <= int((c.y + r + 1) * S); ++y)
      for (int x = int((c.x - r - 1) * S); x <= int((c.x + r + 1) * S); ++x) {
        const double u = (x + 0.5) / S - 0.5 - c.x, v = (y + 0.5) / S - 0.5 - c.y;
        if (u * u + v * v > r * r) continue;
        const float shade = float(0.75 + 0.25 * (u / r));  // lit from the right
        big.at<cv::Vec3f>(y, x) = cv::Vec3f(45, 160, 55) * shade;
      }
  }
  cv::Mat small, img(480, 640, CV_8UC3, cv::Scalar(140, 150, 195));
  cv::resize(big, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  cv::Mat roi = img(cv::Rect(0, 0, 160, 120));
  small.convertTo(roi, CV_8UC3);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x)
      for (int k = 0; k < 3; ++k)
        roi.at<cv::Vec3b>(y, x)[k] =
            cv::saturate_cast<uchar>(roi.at<cv::Vec3b>(y, x)[k] + grain(rng));
  std::vector<uchar> buf;
  cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, 85});
  const cv::Mat coded = cv::imdecode(buf, cv::IMREAD_COLOR);
  MeasureOptions o;
  o.chroma_guide_radius_px = guide_radius;
  const std::vector<Blob> blobs = detect_beads(coded, {0, 0, 160, 120}, o);
  double s = 0;
  int n = 0;
  for (const cv::Point2d& t : truth) {
    double best = 1.5;
    for (const Blob& b : blobs) best = std::min(best, std::hypot(b.px.x - t.x, b.px.y - t.y));
    if (best < 1.5) s += best * best, ++n;
  }
  EXPECT_GE(n, 40) << "guide radius " << guide_radius;
  return n ? std::sqrt(s / n) : 1e9;
}

TEST(BeadsPose, LumaGuidedChromaSharpensJpegCodedBeads) {
  double plain = 0, guided = 0;
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    plain += jpeg_bead_rms(0, seed) / 3;
    guided += jpeg_bead_rms(1, seed) / 3;
  }
  std::printf("JPEG q85 beads: disc fit %.3f px RMS, with the luma-guided chroma %.3f px\n", plain,
              guided);
  EXPECT_LT(guided, 0.8 * plain);  // measured 0.258 vs 0.432 px
  EXPECT_LT(guided, 0.32);
}

}  // namespace
}  // namespace mother::model
