// render/inputs.hpp — the per-frame points and head poses `mother textures` and `mother resynth`
// read besides the model: a points.json (from `mother measure`, or the `<model>.points.json` that
// `mother build-model` writes beside the model).
//
//   std::map<int, render::FramePoints> pts;
//   base::Status s = render::load_frame_points("model.points.json", &pts);
//   const render::FramePoints& f = pts.at(frame_index);                  // points + pose
//
// Pitfalls: points.json frames may lack camera_from_head (pose failed): such frames cannot be
// textured or resynthesised (callers skip them and say so).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>

#include "base/status.hpp"
#include "model/points.hpp"

namespace mother::render {

struct FramePoints {
  int index = 0;
  model::PointSet points;                             // head frame, mm
  std::optional<Eigen::Isometry3d> camera_from_head;  // absent when the pose failed
};

// The frames of a points file, by frame index.
base::Status load_frame_points(const std::string& points_path, std::map<int, FramePoints>* out);
// The same from points already loaded.
std::map<int, FramePoints> frame_points(const model::PointsFile& pf);

}  // namespace mother::render
