// Mirror geometry: reflection properties, the rectangle, and the default placement.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "sim/rig.hpp"
#include "sim/scene.hpp"

namespace mother::sim {
namespace {

TEST(RigMirror, ReflectionIsAnInvolutionWithNegativeDeterminant) {
  Rig rig;
  rig.update();
  const Eigen::Matrix4d M = rig.reflection();
  EXPECT_NEAR((M * M - Eigen::Matrix4d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR((M.topLeftCorner<3, 3>().determinant()), -1.0, 1e-12);
  EXPECT_NEAR(rig.mirror_normal.norm(), 1, 1e-12);
  EXPECT_GT(rig.mirror_distance, 0);
  // n points from the camera toward the mirror: +x (image right) and +z (forward).
  EXPECT_GT(rig.mirror_normal.x(), 0);
  EXPECT_GT(rig.mirror_normal.z(), 0);
  // Points on the plane stay; the camera centre goes to 2dn.
  const Eigen::Vector3d on = rig.mirror_center + 37 * rig.mirror_axis_v - 12 * rig.mirror_axis_h;
  EXPECT_NEAR((rig.reflect(on) - on).norm(), 0.0, 1e-9);
  EXPECT_NEAR((rig.reflect(Eigen::Vector3d::Zero()) - rig.virtual_camera_center()).norm(), 0.0,
              1e-12);
  const Eigen::Vector3d x(-100, 20, 480);
  EXPECT_NEAR((rig.reflect(rig.reflect(x)) - x).norm(), 0.0, 1e-9);
  EXPECT_TRUE((M * x.homogeneous()).head<3>().isApprox(rig.reflect(x)));
  // 45°: the virtual camera looks at 90° from the real one.
  const Eigen::Vector3d view = M.topLeftCorner<3, 3>() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(view.dot(Eigen::Vector3d::UnitZ()), 0, 1e-12);
}

TEST(RigMirror, RectangleLimitsWhatIsSeen) {
  Rig rig;
  rig.update();
  // A point straight behind the mirror centre (along the camera ray) is seen through it.
  EXPECT_TRUE(rig.through_mirror(rig.mirror_center * 1.5));
  // Far outside the rectangle vertically: no.
  EXPECT_FALSE(rig.through_mirror((rig.mirror_center + 400 * rig.mirror_axis_v) * 1.5));
  // On the camera side of the plane: no.
  EXPECT_FALSE(rig.through_mirror(rig.mirror_center * 0.5));
  // The inner edge is seen near the image centre column.
  Eigen::Vector2d px;
  const Eigen::Vector3d edge = rig.mirror_center - 0.5 * rig.mirror.width_mm * rig.mirror_axis_h;
  ASSERT_TRUE(rig.camera.project(edge, &px));
  EXPECT_NEAR(px.x(), rig.camera.width / 2.0 + rig.camera.width / 64.0, 3.0);
}

TEST(RigMirror, DefaultPlacementShowsTheFaceLeftAndTheProfileRight) {
  Scene scene;  // defaults: the head looks at the camera from the left half
  scene.rig.update();
  const Eigen::Matrix4d cfh = scene.camera_from_head(0);
  const Eigen::Vector3d incisors = cfh.topRightCorner<3, 1>();
  Eigen::Vector2d d, m;
  ASSERT_TRUE(scene.rig.camera.project(incisors, &d));
  ASSERT_TRUE(scene.rig.camera.project(scene.rig.reflect(incisors), &m));
  EXPECT_GT(d.x(), 60);
  EXPECT_LT(d.x(), 260);
  EXPECT_GT(m.x(), 380);
  EXPECT_LT(m.x(), 600);
  EXPECT_TRUE(scene.rig.through_mirror(scene.rig.reflect(incisors)));
  // The head's +y (speaker's left) faces the mirror: it points toward the virtual camera.
  const Eigen::Vector3d left = cfh.block<3, 1>(0, 1);
  const Eigen::Vector3d to_virtual = (scene.rig.virtual_camera_center() - incisors).normalized();
  EXPECT_GT(left.dot(to_virtual), 0.9);
  const double dist = incisors.norm();
  EXPECT_GT(dist, 430);
  EXPECT_LT(dist, 600);
}

}  // namespace
}  // namespace mother::sim
