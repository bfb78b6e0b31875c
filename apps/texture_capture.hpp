// apps/texture_capture.hpp — capturing a model's textures from its corpus (paper §3), shared by
// `mother textures` and `mother build-model` (which writes them beside the model it builds).
//
//   std::map<int, render::FramePoints> pts;  render::load_frame_points("points.json", &pts);
//   int rc = apps::capture_textures_for(cmd, "corpus.mkv", "model.yaml", model, rig, labels, pts,
//                                       5, "measured");   // writes model.textures/, 0 on success
//
// Picks `count` extreme training postures by farthest-point selection, captures each one's
// frame in both views keyed to the mesh, fits the blending sharpness kᵢ by the paper's criterion
// and writes <model>.textures/. Prints the picks and the kᵢ. Returns an exit code (0/1/2) after
// printing the error, like a command.
// Pitfall: the points must carry each picked frame's head pose (measured frames without one
// cannot be textured: exit 2 naming the frame).
#pragma once

#include <map>
#include <string>

#include "calib/rig.hpp"
#include "model/face_model.hpp"
#include "model/points.hpp"
#include "render/inputs.hpp"

namespace mother::apps {

int capture_textures_for(const std::string& cmd, const std::string& corpus,
                         const std::string& model_path, const model::FaceModel& model,
                         const calib::Rig& rig, const model::Labels& labels,
                         const std::map<int, render::FramePoints>& points, int count,
                         const std::string& uv_from, const std::string& points_source);

}  // namespace mother::apps
