#include "tests/calib/fixture_util.hpp"

#include <Eigen/Geometry>

namespace mother::calib::testing_util {

Rig truth_rig(const nlohmann::json& t) {
  const auto& r = t.at("rig");
  Rig g;
  g.image_size = {r["image_size"][0].get<int>(), r["image_size"][1].get<int>()};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) g.K(i, j) = r["K"][i][j].get<double>();
  for (int i = 0; i < 5; ++i) g.dist[i] = r["dist"][i].get<double>();
  auto rect = [](const nlohmann::json& a) {
    return capture::PixelRect{a[0].get<int>(), a[1].get<int>(), a[2].get<int>(), a[3].get<int>()};
  };
  g.split.direct = rect(r["split"]["direct"]);
  g.split.mirror = rect(r["split"]["mirror"]);
  g.mirror_normal = {r["mirror"]["normal"][0].get<double>(), r["mirror"]["normal"][1].get<double>(),
                     r["mirror"]["normal"][2].get<double>()};
  g.mirror_distance_mm = r["mirror"]["distance_mm"].get<double>();
  return g;
}

std::vector<VisibleTag> visible_tags(const nlohmann::json& truth, const nlohmann::json& fr,
                                     const Rig& rig, const TargetLayout& layout, double margin,
                                     double min_facing) {
  const auto& m = truth.at("rig").at("mirror");
  const Eigen::Vector3d n = rig.mirror_normal,
                        centre(m["center_mm"][0].get<double>(), m["center_mm"][1].get<double>(),
                               m["center_mm"][2].get<double>());
  // The mirror rectangle's axes as sim/rig.hpp builds them: vertical = camera y, horizontal in
  // the plane, orthogonal to it.
  const Eigen::Vector3d av(0, 1, 0), ah = n.cross(av).normalized();
  const double half_w = m["size_mm"][0].get<double>() / 2,
               half_h = m["size_mm"][1].get<double>() / 2;
  const Eigen::Vector3d eye_m = 2 * rig.mirror_distance_mm * n;
  Eigen::Matrix4d cft;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) cft(r, c) = fr["camera_from_target"][r][c].get<double>();
  std::vector<VisibleTag> out;
  for (const TagGeometry& g : layout.tags)
    for (int v = 0; v < 2; ++v) {
      const Eigen::Vector3d c = (cft * g.center().homogeneous()).head<3>();
      const Eigen::Vector3d nt = cft.topLeftCorner<3, 3>() * g.normal();
      VisibleTag vt;
      vt.view = v ? TagView::kMirror : TagView::kDirect;
      vt.id = g.id;
      vt.facing = nt.dot(((v ? eye_m : Eigen::Vector3d::Zero()) - c).normalized());
      if (vt.facing < min_facing) continue;
      bool inside = true;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d x = (cft * g.corners_in_target[k].homogeneous()).head<3>();
        const Rig::Projection p = rig.project(x);
        vt.corners[k] = v ? p.mirror : p.direct;
        const capture::PixelRect& r = v ? rig.split.mirror : rig.split.direct;
        const cv::Point2d& q = vt.corners[k];
        inside = inside && (v ? p.mirror_valid : p.direct_valid) && q.x > r.x + margin &&
                 q.x < r.x + r.w - 1 - margin && q.y > r.y + margin && q.y < r.y + r.h - 1 - margin;
        if (v && inside) {
          // The ray to the reflected corner must cross the plane inside the mirror rectangle.
          const Eigen::Vector3d xr = rig.reflect(x);
          const Eigen::Vector3d hit = xr * (rig.mirror_distance_mm / n.dot(xr)) - centre;
          inside = std::abs(hit.dot(ah)) < half_w && std::abs(hit.dot(av)) < half_h;
        }
      }
      if (inside) out.push_back(vt);
    }
  return out;
}

}  // namespace mother::calib::testing_util
