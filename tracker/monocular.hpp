// tracker/monocular.hpp — where to start tracking with a camera that has no mirror.
//
//   Eigen::Isometry3d start = tracker::monocular_start_pose(textures.textures[0]);
//   trk.set_initial_pose(start);  trk.reset();   // frame 0 re-initialised around it
//
// With the mirror, FrameTracker starts from the neutral texture's training pose, triangulated
// through the rig (texture_pose). Without one that triangulation is impossible, and the training
// pose itself is the wrong guess: the corpus was filmed with the face in the direct half of a
// mirror rig (120 mm left of the optical axis on the fixtures, turned 14° to look at the
// camera), while a person in front of a webcam sits near the middle of the picture and looks at
// it. So the start is the texture's stored pose (Texture::camera_from_head) turned about the
// camera's vertical axis (through its centre) until the face's centre (its vertices' centroid)
// is in the middle column of the picture: the same height and distance, still facing the
// camera. The face detection of the re-initialisation then
// corrects the position — but only as one candidate among others scored by their coarse cost,
// and a candidate on flat background scores well (a gain near 0 explains a flat patch), so a
// start near the face matters.
//
// Pitfalls: a texture set saved before poses were stored has camera_from_head = identity: the
// function returns false and leaves *pose alone (FrameTracker's default start stays).
// Threads: pure function.
#pragma once

#include <Eigen/Geometry>

#include "render/texture.hpp"

namespace mother::tracker {

// The start pose described above; false when the texture has no stored pose or no vertices.
bool monocular_start_pose(const render::Texture& texture, Eigen::Isometry3d* pose);

}  // namespace mother::tracker
