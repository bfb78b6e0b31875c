#include "render/inputs.hpp"

namespace mother::render {

using capture::Status;

Status load_rig_any(const std::string& path, calib::Rig* rig) {
  if (path.size() > 5 && path.substr(path.size() - 5) == ".json") {
    model::Truth t;
    Status s = model::load_truth(path, &t);
    if (!s.ok()) return s;
    *rig = t.rig;
    return Status();
  }
  return calib::Rig::load(path, rig);
}

Status load_frame_points(const std::string& points_path, const std::string& truth_path,
                         std::map<int, FramePoints>* out) {
  out->clear();
  if (points_path.empty() == truth_path.empty())
    return Status::Error(Status::kBadInput, "give exactly one of --points and --truth");
  if (!truth_path.empty()) {
    model::Truth t;
    Status s = model::load_truth(truth_path, &t);
    if (!s.ok()) return s;
    for (const model::TruthFrame& f : t.frames)
      (*out)[f.index] = {f.index, f.points, Eigen::Isometry3d(f.camera_from_head)};
    return Status();
  }
  model::PointsFile pf;
  Status s = model::load_points(points_path, &pf);
  if (!s.ok()) return s;
  for (const model::MeasuredFrame& f : pf.frames) {
    FramePoints fp{f.index, f.points, std::nullopt};
    if (f.camera_from_head) fp.camera_from_head = Eigen::Isometry3d(*f.camera_from_head);
    (*out)[f.index] = fp;
  }
  return Status();
}

}  // namespace mother::render
