#include "model/eval_truth.hpp"

#include "model/points_json.hpp"

namespace mother::model {

using json = nlohmann::json;
using base::Status;

namespace {

Status bad(const std::string& m) { return Status::Error(Status::kBadInput, m); }

}  // namespace

const TruthFrame* Truth::frame(int index) const {
  if (index >= 0 && index < int(frames.size()) && frames[index].index == index)
    return &frames[index];
  for (const TruthFrame& f : frames)
    if (f.index == index) return &f;
  return nullptr;
}

Status load_truth(const std::string& path, Truth* out) {
  json j;
  Status s = read_json(path, &j);
  if (!s.ok()) return s;
  Truth t;
  try {
    const json& r = j.at("rig");
    t.rig.image_size = {r.at("image_size")[0].get<int>(), r.at("image_size")[1].get<int>()};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) t.rig.K(a, b) = r.at("K")[a][b].get<double>();
    for (int k = 0; k < 5; ++k) t.rig.dist[k] = r.at("dist")[k].get<double>();
    auto rect = [](const json& a) {
      return capture::PixelRect{a[0].get<int>(), a[1].get<int>(), a[2].get<int>(), a[3].get<int>()};
    };
    t.rig.split.direct = rect(r.at("split").at("direct"));
    t.rig.split.mirror = rect(r.at("split").at("mirror"));
    const json& n = r.at("mirror").at("normal");
    t.rig.mirror_normal = Eigen::Vector3d(n[0], n[1], n[2]).normalized();
    t.rig.mirror_distance_mm = r.at("mirror").at("distance_mm").get<double>();
    t.point_names = j.at("point_names").get<std::vector<std::string>>();
    if (t.point_names != point_names())
      return bad(path + ": point_names differ from B01..B32 L01..L30 UT LT");
    t.rigid = j.at("rigid").get<std::vector<bool>>();
    if (j.contains("target_from_head")) {
      Eigen::Matrix4d m;
      if (!json_mat(j["target_from_head"], &m)) return bad(path + ": bad target_from_head");
      t.target_from_head = m;
    }
    for (const json& fr : j.at("frames")) {
      TruthFrame f;
      f.index = fr.at("index").get<int>();
      if (fr.contains("phoneme") && fr["phoneme"].is_string()) f.phoneme = fr["phoneme"];
      if (!json_mat(fr.at("camera_from_head"), &f.camera_from_head))
        return bad(path + ": frame " + std::to_string(f.index) + ": bad camera_from_head");
      if (fr.contains("camera_from_target")) {
        Eigen::Matrix4d m;
        if (json_mat(fr["camera_from_target"], &m)) f.camera_from_target = m;
      }
      if (!json_points(fr.at("points_in_head"), &f.points))
        return bad(path + ": frame " + std::to_string(f.index) + ": bad points_in_head");
      if (fr.contains("points_px")) {
        for (int v = 0; v < 2; ++v) {
          const json& a = fr["points_px"][v == 0 ? "direct" : "mirror"];
          auto& dst = v == 0 ? f.direct_px : f.mirror_px;
          for (int i = 0; i < kPoints && i < int(a.size()); ++i)
            if (a[i].is_array()) dst[i] = Eigen::Vector2d(a[i][0], a[i][1]);
        }
      }
      t.frames.push_back(std::move(f));
    }
  } catch (const std::exception& e) {
    return bad(path + ": not a truth file: " + e.what());
  }
  std::string why;
  if (!t.rig.check(&why)) return bad(path + ": " + why);
  *out = std::move(t);
  return Status::Ok();
}

}  // namespace mother::model
