#include "model/eval_truth.hpp"

#include <limits>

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
    if (!j.is_object()) return bad(path + ": 'rig' is missing (not a truth file)");
    const json& r = j_at(j, "rig", "rig");
    double v[5];
    j_numbers(j_at(r, "image_size", "rig.image_size"), "rig.image_size", 2, v);
    t.rig.image_size = {j_int(r["image_size"][0], "rig.image_size[0]", 1, 1 << 16),
                        j_int(r["image_size"][1], "rig.image_size[1]", 1, 1 << 16)};
    const json& K = j_array(j_at(r, "K", "rig.K"), "rig.K", 3);
    for (int a = 0; a < 3; ++a) {
      j_numbers(K[size_t(a)], "rig.K[" + std::to_string(a) + "]", 3, v);
      for (int b = 0; b < 3; ++b) t.rig.K(a, b) = v[b];
    }
    j_numbers(j_at(r, "dist", "rig.dist"), "rig.dist", 5, v);
    for (int k = 0; k < 5; ++k) t.rig.dist[k] = v[k];
    const json& split = j_at(r, "split", "rig.split");
    auto rect = [&](const char* key) {
      const std::string name = std::string("rig.split.") + key;
      const json& a = j_array(j_at(split, key, name), name, 4);
      int x[4];
      for (int i = 0; i < 4; ++i)
        x[i] = j_int(a[size_t(i)], name + "[" + std::to_string(i) + "]", i < 2 ? 0 : 1, 1 << 16);
      return capture::PixelRect{x[0], x[1], x[2], x[3]};
    };
    t.rig.split.direct = rect("direct");
    // A camera without a mirror (sim's `camera: {mirror: false}`): "rig.mirror": null and
    // "rig.split.mirror": null, both or neither — a monocular rig, no plane, no mirror view.
    const bool no_split_mirror = split.contains("mirror") && split["mirror"].is_null();
    if (!no_split_mirror) t.rig.split.mirror = rect("mirror");
    const json& mirror = j_at(r, "mirror", "rig.mirror");
    if (mirror.is_null() != no_split_mirror)
      return bad(path + ": 'rig.mirror' and 'rig.split.mirror' must both be null (no mirror) " +
                 "or neither");
    if (mirror.is_null()) {
      const capture::PixelRect direct = t.rig.split.direct;
      t.rig = calib::Rig::make_monocular(t.rig.image_size, t.rig.K, t.rig.dist);
      t.rig.split.direct = direct;
    } else {
      j_numbers(j_at(mirror, "normal", "rig.mirror.normal"), "rig.mirror.normal", 3, v);
      const Eigen::Vector3d n(v[0], v[1], v[2]);
      if (!(n.norm() > 1e-9)) return bad(path + ": 'rig.mirror.normal' must not be zero");
      t.rig.mirror_normal = n.normalized();
      t.rig.mirror_distance_mm =
          j_number(j_at(mirror, "distance_mm", "rig.mirror.distance_mm"), "rig.mirror.distance_mm");
    }
    const json& names = j_array(j_at(j, "point_names", "point_names"), "point_names", kPoints);
    for (size_t i = 0; i < names.size(); ++i) {
      if (!names[i].is_string())
        return bad(path + ": 'point_names[" + std::to_string(i) + "]' must be a string");
      t.point_names.push_back(names[i].get<std::string>());
    }
    if (t.point_names != point_names())
      return bad(path + ": 'point_names' differ from B01..B32 L01..L30 UT LT");
    t.rigid = j_bools(j_at(j, "rigid", "rigid"), "rigid", kPoints);
    if (j.contains("target_from_head"))
      t.target_from_head = j_mat4(j["target_from_head"], "target_from_head");
    const json& frames = j_array(j_at(j, "frames", "frames"), "frames", -1);
    for (size_t k = 0; k < frames.size(); ++k) {
      const json& fr = frames[k];
      const std::string at = "frames[" + std::to_string(k) + "]";
      TruthFrame f;
      f.index = j_int(j_at(fr, "index", at + ".index"), at + ".index", 0,
                      std::numeric_limits<int>::max());
      if (fr.contains("phoneme") && fr["phoneme"].is_string()) f.phoneme = fr["phoneme"];
      f.camera_from_head =
          j_mat4(j_at(fr, "camera_from_head", at + ".camera_from_head"), at + ".camera_from_head");
      if (fr.contains("camera_from_target") && !fr["camera_from_target"].is_null())
        f.camera_from_target = j_mat4(fr["camera_from_target"], at + ".camera_from_target");
      j_points3(j_at(fr, "points_in_head", at + ".points_in_head"), at + ".points_in_head", kPoints,
                true, [&](int i, const Eigen::Vector3d& x) { f.points.set(i, x); });
      if (fr.contains("points_px")) {
        for (int w = 0; w < 2; ++w) {
          const char* view = w == 0 ? "direct" : "mirror";
          const std::string name = at + ".points_px." + view;
          const json& a = j_array(j_at(fr["points_px"], view, name), name, kPoints);
          auto& dst = w == 0 ? f.direct_px : f.mirror_px;
          for (int i = 0; i < kPoints; ++i) {
            if (a[size_t(i)].is_null()) continue;
            j_numbers(a[size_t(i)], name + "[" + std::to_string(i) + "]", 2, v);
            dst[size_t(i)] = Eigen::Vector2d(v[0], v[1]);
          }
        }
      }
      t.frames.push_back(std::move(f));
    }
  } catch (const std::exception& e) {
    return bad(path + ": " + e.what());
  }
  std::string why;
  if (!t.rig.check(&why)) return bad(path + ": " + why);
  *out = std::move(t);
  return Status::Ok();
}

}  // namespace mother::model
