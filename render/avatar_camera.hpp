// render/avatar_camera.hpp — the virtual camera in front of the face that the avatar is seen
// from, shared by the OpenGL renderer and the CPU fallback so both draw the same picture.
//
//   render::AvatarCameraOptions o;  o.width = 640;  o.height = 480;
//   render::AvatarCamera cam = render::AvatarCamera::frontal(model, o);
//   calib::Rig rig = cam.rig();                 // a pinhole "rig" whose direct view is the camera
//   Eigen::Isometry3d camera_from_head = cam.camera_from_head;
//   Eigen::Matrix4f proj = cam.gl_projection(), view = cam.gl_view();
//
// Axes: camera_from_head uses OpenCV's axes (x right, y down, z forward, mm); the camera sits on
// the head's +x axis (in front of the face; `yaw_deg` turns it about +z toward the speaker's
// left, where the mesh has beads), looking at the centre of the mean mesh's bounding box, +z up
// (with `symmetric`, the box widened to its mirror image about y = 0, so the centre is on the
// midline).
// Without mirroring the speaker's left is on the image's right (as someone facing them sees it);
// `mirror` (the default, a selfie view) flips the picture left-right.
// Pixel convention: OpenCV's (pixel centres at integers), principal point (W−1)/2, (H−1)/2, so a
// horizontal flip of the image is exactly the mirrored view, and the GL projection maps pixel
// centres exactly where calib::Rig projects them.
// Pitfalls: rig() puts the mirror view out of the way (a 2×2 rectangle in the corner, a mirror
// plane behind the camera) — only its direct view is meaningful.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "calib/rig.hpp"
#include "model/face_model.hpp"

namespace mother::render {

struct AvatarCameraOptions {
  int width = 640;         // image width, pixels (even, 16–4096)
  int height = 480;        // image height, pixels (even, 16–4096)
  double fov_deg = 20;     // vertical field of view, degrees (5–90); narrow = less perspective
  double fill = 0.80;      // fraction of the image height the face's bounding box spans (0.1–1)
  double yaw_deg = 0;      // camera turned about the head's +z axis toward the speaker's left
  double pitch_deg = 0;    // camera raised above the face (looking down), degrees
  bool mirror = true;      // selfie view: flip left-right
  bool symmetric = false;  // frame the face's box and its mirror image about y = 0 (the avatar
                           // face, render/avatar_face.hpp): the camera then sits on the midline
  bool check(std::string* why) const;
};

struct AvatarCamera {
  int width = 640, height = 480;
  double fx = 1, fy = 1, cx = 0, cy = 0;                               // OpenCV intrinsics, pixels
  Eigen::Isometry3d camera_from_head = Eigen::Isometry3d::Identity();  // OpenCV axes, mm
  double znear_mm = 10, zfar_mm = 2000;                                // depth range for OpenGL
  bool mirror = true;

  static AvatarCamera frontal(const model::FaceModel& model, const AvatarCameraOptions& o);
  // Pinhole rig (no distortion) whose direct view is this camera (see pitfalls).
  calib::Rig rig() const;
  // OpenGL matrices (column-major Eigen): view = GL axes from head; projection includes the
  // mirror flip (so the winding of front faces flips too when mirror is on).
  Eigen::Matrix4f gl_view() const;
  Eigen::Matrix4f gl_projection() const;
  // Full-frame pixel of a head-frame point as drawn (mirror applied); false behind the camera.
  bool project(const Eigen::Vector3d& x_in_head, Eigen::Vector2d* px) const;
};

}  // namespace mother::render
