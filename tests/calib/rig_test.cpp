// Rig: projection through the mirror, triangulation back, file round trip.
#include "calib/rig.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <random>

#include "tests/calib/synth_util.hpp"

namespace mother::calib {
namespace {

TEST(Rig, MirrorProjectionMatchesOpenCvOnTheReflectedPoint) {
  Rig rig = synth::make_rig(45);
  const Eigen::Vector3d x(-60, 10, 560);
  Rig::Projection p = rig.project(x);
  ASSERT_TRUE(p.direct_valid);
  ASSERT_TRUE(p.mirror_valid);
  // Independent path: reflection by the 4×4 matrix, projection by cv::projectPoints.
  Eigen::Vector4d xr = rig.reflection() * Eigen::Vector4d(x.x(), x.y(), x.z(), 1);
  std::vector<cv::Point3d> pts{{x.x(), x.y(), x.z()}, {xr.x(), xr.y(), xr.z()}};
  std::vector<cv::Point2d> px;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), rig.K, rig.dist, px);
  EXPECT_NEAR(p.direct.x, px[0].x, 1e-9);
  EXPECT_NEAR(p.direct.y, px[0].y, 1e-9);
  EXPECT_NEAR(p.mirror.x, px[1].x, 1e-9);
  EXPECT_NEAR(p.mirror.y, px[1].y, 1e-9);
  EXPECT_LT(p.direct.x, 320);  // left half
  EXPECT_GT(p.mirror.x, 320);  // right half
  const Eigen::Matrix3d D3 = rig.reflection().topLeftCorner<3, 3>();
  EXPECT_NEAR(D3.determinant(), -1, 1e-12);
  EXPECT_TRUE((rig.reflection() * rig.reflection()).isIdentity(1e-12));
}

TEST(Rig, BehindTheMirrorOrCameraIsInvalid) {
  Rig rig = synth::make_rig(45);
  EXPECT_FALSE(rig.project({0, 0, -100}).direct_valid);
  EXPECT_FALSE(rig.project({400, 0, 600}).mirror_valid);  // beyond the mirror plane
}

TEST(Rig, ProjectThenTriangulateIsIdentity) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (double angle : {40.0, 45.0, 50.0}) {
    Rig rig = synth::make_rig(angle);
    int tested = 0;
    for (int i = 0; i < 500; ++i) {
      Eigen::Vector3d x(-60 + 60 * U(rng), 60 * U(rng), 560 + 80 * U(rng));
      Rig::Projection p = rig.project(x);
      if (!p.direct_valid || !p.mirror_valid) continue;
      ++tested;
      Rig::Triangulation t = rig.triangulate(p.direct, p.mirror);
      ASSERT_TRUE(t.ok);
      EXPECT_LT((t.x_in_camera - x).norm(), 1e-6) << "angle " << angle;
      EXPECT_LT(t.residual_px, 1e-6);
    }
    EXPECT_GT(tested, 100);
  }
}

TEST(Rig, TriangulationResidualGrowsWithInconsistentPixels) {
  Rig rig = synth::make_rig(45);
  Rig::Projection p = rig.project({-50, 0, 560});
  Rig::Triangulation t = rig.triangulate(p.direct, p.mirror + cv::Point2d(0, 3));  // off-epipolar
  ASSERT_TRUE(t.ok);
  EXPECT_GT(t.residual_px, 0.5);
  EXPECT_LT(t.residual_px, 3);
}

TEST(Rig, SaveLoadRoundTrip) {
  Rig rig = synth::make_rig(47.5, 433.25);
  rig.split.direct = {0, 10, 300, 460};
  rig.split.mirror = {310, 0, 330, 480};
  rig.rms_direct_px = 0.125;
  rig.rms_mirror_px = 0.25;
  rig.rms_all_px = 0.2;
  rig.frames_used = 42;
  rig.date = "2026-12-13T08:00:00Z";
  const std::string path = testing::TempDir() + "/rig_roundtrip.yaml";
  ASSERT_TRUE(rig.save(path).ok());
  Rig back;
  base::Status s = Rig::load(path, &back);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(back.image_size, rig.image_size);
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(back.K.val[i], rig.K.val[i]);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(back.dist[i], rig.dist[i]);
  EXPECT_EQ(back.split.direct, rig.split.direct);
  EXPECT_EQ(back.split.mirror, rig.split.mirror);
  EXPECT_LT((back.mirror_normal - rig.mirror_normal).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(back.mirror_distance_mm, rig.mirror_distance_mm);
  EXPECT_DOUBLE_EQ(back.rms_mirror_px, 0.25);
  EXPECT_EQ(back.frames_used, 42);
  EXPECT_EQ(back.date, rig.date);
  std::remove(path.c_str());
}

TEST(Rig, LoadRejectsGarbageNamingTheFile) {
  const std::string path = testing::TempDir() + "/not_a_rig.yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("%YAML:1.0\n---\nfoo: 1\n", f);
  std::fclose(f);
  Rig r;
  base::Status s = Rig::load(path, &r);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find(path), std::string::npos);
  EXPECT_FALSE(Rig::load("/nonexistent/rig.yaml", &r).ok());
  std::remove(path.c_str());
}

}  // namespace
}  // namespace mother::calib
