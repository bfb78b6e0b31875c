#include "tracker/monocular.hpp"

#include <cmath>

namespace mother::tracker {

bool monocular_start_pose(const render::Texture& t, Eigen::Isometry3d* pose) {
  if (t.camera_from_head.isIdentity() || t.vertices.empty()) return false;
  Eigen::Isometry3d T;
  T.matrix() = t.camera_from_head;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& v : t.vertices) c += v.cast<double>();
  c = T * (c / double(t.vertices.size()));
  if (!(c.z() > 1e-3) || !c.allFinite()) return false;
  // About the camera's vertical axis only: the face moves sideways into the middle at the same
  // height and distance, still facing the camera. (Bringing the centre onto the axis with the
  // shortest rotation also pitched the head ~3° and lowered it 23 mm on the fixtures: every
  // frame of a monocular apa-ipi-upu was then lost.)
  const double yaw = std::atan2(c.x(), c.z());
  *pose = Eigen::Isometry3d(Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitY())) * T;
  return true;
}

}  // namespace mother::tracker
