// render/inputs.hpp — what `mother textures` and `mother resynth` read besides the model: the
// rig (a calibrated rig.yaml, or for development a simulator truth JSON's true rig) and the
// per-frame points and head poses (a points.json from `mother measure`, or a truth JSON).
//
//   calib::Rig rig;
//   capture::Status s = render::load_rig_any("rig.yaml", &rig);          // or "x.truth.json"
//   std::map<int, render::FramePoints> pts;
//   s = render::load_frame_points("points.json", "", &pts);              // or ("", truth)
//   const render::FramePoints& f = pts.at(frame_index);                  // points + pose
//
// Pitfalls: points.json frames may lack camera_from_head (pose failed): such frames cannot be
// textured or resynthesised (callers skip them and say so). Truth JSONs are big: loaded once.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>

#include "calib/rig.hpp"
#include "capture/status.hpp"
#include "model/points.hpp"

namespace mother::render {

struct FramePoints {
  int index = 0;
  model::PointSet points;                             // head frame, mm
  std::optional<Eigen::Isometry3d> camera_from_head;  // absent when the pose failed
};

// A path ending in ".json" is a truth JSON (its "rig"), anything else a rig.yaml.
capture::Status load_rig_any(const std::string& path, calib::Rig* rig);

// Exactly one of points_path / truth_path non-empty.
capture::Status load_frame_points(const std::string& points_path, const std::string& truth_path,
                                  std::map<int, FramePoints>* out);

}  // namespace mother::render
