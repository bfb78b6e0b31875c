// truth_errors: the RMS over all points, by kind, and the posture's share without the pose.
#include "tracker/evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/tracker/tracker_fixture_util.hpp"

namespace mother::tracker {
namespace {

using tracker_test::inputs;

TEST(TruthErrors, KindsAndShapeSeparateThePoseFromThePosture) {
  const model::FaceModel& m = inputs().model;
  model::Params p = model::Params::Zero();
  p[model::kJawOpening] = 1.0;
  model::TruthFrame t;
  t.points = m.points(p);
  int lips = 0, all = 0;
  for (int i = 0; i < model::kPoints; ++i) {
    all += t.points.valid[i];
    lips += t.points.valid[i] && i >= model::kFirstLip && i < model::kFirstLip + model::kLipPoints;
  }
  ASSERT_TRUE(t.points.valid[model::kFirstLip + 4]);
  Eigen::Isometry3d truth_pose = Eigen::Isometry3d::Identity();
  truth_pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).matrix();
  truth_pose.translation() = Eigen::Vector3d(-20, 10, 480);
  t.camera_from_head = truth_pose.matrix();

  // Same posture, a head pose 1° and 2 mm off: every point is off, the shape is not.
  Eigen::Isometry3d off = truth_pose;
  off.linear() = off.linear() * Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitZ()).matrix();
  off.translation() += Eigen::Vector3d(2, 0, 0);
  TruthErrors e = truth_errors(m, p, off, t);
  EXPECT_GT(e.points_rmse_mm, 1.0);
  EXPECT_LT(e.shape_rmse_mm, 1e-9);
  EXPECT_NEAR(e.rot_err_deg, 1.0, 1e-9);
  EXPECT_NEAR(e.trans_err_mm, 2.0, 1e-9);

  // The true pose, one lip point 3 mm off in the truth: only the lips' RMS sees it.
  t.points.x[model::kFirstLip + 4] += Eigen::Vector3d(0, 0, 3);
  e = truth_errors(m, p, truth_pose, t);
  EXPECT_NEAR(e.lips_rmse_mm, 3 / std::sqrt(double(lips)), 1e-9);
  EXPECT_NEAR(e.beads_rmse_mm, 0, 1e-9);
  EXPECT_NEAR(e.teeth_rmse_mm, 0, 1e-9);
  EXPECT_NEAR(e.points_rmse_mm, 3 / std::sqrt(double(all)), 1e-9);
  EXPECT_GT(e.shape_rmse_mm, 0.2);  // a deformation no rigid motion removes
  EXPECT_LE(e.shape_rmse_mm, e.points_rmse_mm + 1e-12);
}

}  // namespace
}  // namespace mother::tracker
