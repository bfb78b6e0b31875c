#include "render/inputs.hpp"

namespace mother::render {

using base::Status;

std::map<int, FramePoints> frame_points(const model::PointsFile& pf) {
  std::map<int, FramePoints> out;
  for (const model::MeasuredFrame& f : pf.frames) {
    FramePoints fp{f.index, f.points, std::nullopt};
    if (f.camera_from_head) fp.camera_from_head = Eigen::Isometry3d(*f.camera_from_head);
    out[f.index] = fp;
  }
  return out;
}

Status load_frame_points(const std::string& points_path, std::map<int, FramePoints>* out) {
  out->clear();
  model::PointsFile pf;
  Status s = model::load_points(points_path, &pf);
  if (!s.ok()) return s;
  *out = frame_points(pf);
  return Status();
}

}  // namespace mother::render
