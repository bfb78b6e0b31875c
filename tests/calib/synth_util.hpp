// tests/calib/synth_util.hpp — synthetic mirror rigs, targets and detections for calib/ tests.
//
//   calib::Rig rig = synth::make_rig(45);
//   calib::TargetLayout layout = synth::make_layout();
//   synth::Scene s = synth::make_scene(rig, layout, 40, /*noise_px=*/0.1, /*seed=*/1);
//   // s.frames: detections (corners projected through the rig, with noise), s.camera_from_target
#pragma once

#include <Eigen/Core>
#include <vector>

#include "calib/calibrate.hpp"
#include "calib/layout.hpp"
#include "calib/rig.hpp"

namespace mother::synth {

// 640×480, fx 650, fy 652, mild distortion, mirror at `angle_deg` to the optical axis, d = 450.
calib::Rig make_rig(double angle_deg = 45, double distance_mm = 450);
// A 3D bite-plane object: a front face (6 tags, seen directly), a side face (4 tags, seen in the
// mirror) and optionally a 45° bevel (2 tags seen in both views). 20 mm tags.
// target_from_head: a fixed offset and rotation.
calib::TargetLayout make_layout(bool bevel = true);

struct Scene {
  std::vector<calib::FrameTags> frames;
  std::vector<Eigen::Matrix4d> camera_from_target;  // per frame (same index)
};
// Random target poses near (−60, 0, 550) mm (±rot_deg about each axis); tags that face each
// (real or virtual) camera and land inside its view are "detected", corners with Gaussian noise.
Scene make_scene(const calib::Rig& rig, const calib::TargetLayout& layout, int frames,
                 double noise_px, unsigned seed, double rot_deg = 20);

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
// Rotation angle (deg) and translation distance (mm) between two rigid transforms.
void pose_error(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, double* rot_deg, double* t_mm);

}  // namespace mother::synth
