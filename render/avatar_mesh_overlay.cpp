// render/avatar_mesh_overlay.cpp — the fitted mesh projected into both views of the camera frame.
#include "render/avatar_mesh_overlay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/points.hpp"

namespace mother::render {

MeshOverlay::MeshOverlay(const FaceMesh& mesh, const calib::Rig& rig) : mesh_(mesh), rig_(rig) {
  points_ = std::min(model::kPoints, mesh.vertex_count());
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (a != b) edges_.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
}

int MeshOverlay::index(int v, int view) const {
  if (v < points_) return view * points_ + v;
  const int rest = mesh_.vertex_count() - points_;
  return 2 * points_ + view * rest + (v - points_);
}

void MeshOverlay::fill(const model::Params& params, const Eigen::Isometry3d& camera_from_head,
                       AvatarUpdate* u) {
  const int V = mesh_.vertex_count();
  mesh_.vertices(params, &v_);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  u->overlay_px.assign(size_t(2 * V), Eigen::Vector2f(nan, nan));
  for (int i = 0; i < V; ++i) {
    const calib::Rig::Projection p = rig_.project(camera_from_head * v_[size_t(i)].cast<double>());
    if (p.direct_valid)
      u->overlay_px[size_t(index(i, 0))] = Eigen::Vector2f(float(p.direct.x), float(p.direct.y));
    if (p.mirror_valid)
      u->overlay_px[size_t(index(i, 1))] = Eigen::Vector2f(float(p.mirror.x), float(p.mirror.y));
  }
  u->overlay_edges.clear();
  for (int view = 0; view < 2; ++view)
    for (const auto& e : edges_) {
      const int a = index(e[0], view), b = index(e[1], view);
      if (std::isfinite(u->overlay_px[size_t(a)].x()) &&
          std::isfinite(u->overlay_px[size_t(b)].x()))
        u->overlay_edges.push_back({a, b});
    }
  u->overlay_dots = 2 * points_;
}

}  // namespace mother::render
