// model/draw.hpp — pictures of the model, like the paper's Figure 1: the mesh of a posture in
// two orthographic views (front: y to the image right = speaker's left, z up; profile: x to the
// image right = forward, z up), and overlays of measurements on camera frames.
//
//   cv::Mat img = model::draw_mesh(m.topology, m.points(p), model::OrthoView::kFront, 320);
//   cv::Mat fig = model::draw_parameter_extremes(m, model::kJawOpening, 3.0, 320);
//
// Pitfalls: the scale is fixed (mm per pixel from the mean posture's extent) so that panels of
// one figure compare; points outside the panel are clipped.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <opencv2/core.hpp>

#include "model/face_model.hpp"

namespace mother::model {

enum class OrthoView { kFront, kProfile };

// `px_per_mm`, `centre` (head frame, mm) fix the framing; panel is size × size pixels.
cv::Mat draw_mesh(const Topology& t, const PointSet& p, OrthoView view, int size, double px_per_mm,
                  const Eigen::Vector3d& centre);

// [front −k | front +k | profile −k | profile +k] for parameter `param`, with captions.
cv::Mat draw_parameter_extremes(const FaceModel& m, int param, double k, int size);

}  // namespace mother::model
