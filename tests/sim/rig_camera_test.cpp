// The virtual camera matches OpenCV's projection model exactly.
#include <gtest/gtest.h>

#include <random>

#include "sim/camera.hpp"
#include "tests/sim/rig_opencv.hpp"

namespace mother::sim {
namespace {

TEST(RigCamera, ProjectMatchesOpenCV) {
  CameraModel cam;
  cam.k1 = -0.12, cam.k2 = 0.05, cam.p1 = 0.002, cam.p2 = -0.001, cam.k3 = 0.01;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<cv::Point3d> obj;
  for (int i = 0; i < 200; ++i) obj.emplace_back(200 * u(rng), 150 * u(rng), 500 + 200 * u(rng));
  cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  cv::Mat dist = (cv::Mat_<double>(1, 5) << cam.k1, cam.k2, cam.p1, cam.p2, cam.k3);
  std::vector<cv::Point2d> img;
  ASSERT_TRUE(testing::reference_project(obj, cv::Mat::zeros(3, 1, CV_64F),
                                         cv::Mat::zeros(3, 1, CV_64F), K, dist, &img))
      << "cv::projectPoints not found in libopencv_calib3d";
  for (size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.project({obj[i].x, obj[i].y, obj[i].z}, &px));
    EXPECT_NEAR(px.x(), img[i].x, 1e-9);
    EXPECT_NEAR(px.y(), img[i].y, 1e-9);
    // Round trip through undistort.
    Eigen::Vector2d xn = cam.undistort(px);
    EXPECT_NEAR(xn.x(), obj[i].x / obj[i].z, 1e-10);
    EXPECT_NEAR(xn.y(), obj[i].y / obj[i].z, 1e-10);
  }
  Eigen::Vector2d px;
  EXPECT_FALSE(cam.project({1, 1, -5}, &px));
}

TEST(RigCamera, CheckRejectsBadModels) {
  CameraModel cam;
  std::string why;
  EXPECT_TRUE(cam.check(&why)) << why;
  CameraModel bad = cam;
  bad.k1 = -0.5;  // folds over inside the image
  bad.k2 = -0.3;
  EXPECT_FALSE(bad.check(&why));
  EXPECT_NE(why.find("monotonic"), std::string::npos) << why;
  bad = cam;
  bad.cx = 900;
  EXPECT_FALSE(bad.check(&why));
  EXPECT_NE(why.find("principal"), std::string::npos);
}

TEST(RigCamera, ResizedKeepsTheFieldOfView) {
  CameraModel cam;
  CameraModel big = cam.resized(1280, 960);
  Eigen::Vector2d a, b;
  ASSERT_TRUE(cam.project({30, -20, 400}, &a));
  ASSERT_TRUE(big.project({30, -20, 400}, &b));
  EXPECT_NEAR(b.x() + 0.5, 2 * (a.x() + 0.5), 1e-9);
  EXPECT_NEAR(b.y() + 0.5, 2 * (a.y() + 0.5), 1e-9);
}

}  // namespace
}  // namespace mother::sim
