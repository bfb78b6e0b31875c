#include "sim/mesh.hpp"

#include <Eigen/Geometry>  // cross()

namespace mother::sim {

void Mesh::compute_normals() {
  normals.assign(positions.size(), Eigen::Vector3f::Zero());
  for (const auto& t : triangles) {
    const Eigen::Vector3f& a = positions[t[0]];
    // Cross product length is twice the area: the average is area-weighted for free.
    Eigen::Vector3f n = (positions[t[1]] - a).cross(positions[t[2]] - a);
    for (int k = 0; k < 3; ++k) normals[t[k]] += n;
  }
  for (auto& n : normals) {
    float len = n.norm();
    n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f(0, 0, 1);
  }
}

void Mesh::append(const Mesh& o) {
  const int base = int(positions.size());
  const int tex_base = int(textures.size());
  auto fill = [&](auto& dst, const auto& src, auto def) {
    if (src.size() == o.positions.size())
      dst.insert(dst.end(), src.begin(), src.end());
    else
      dst.insert(dst.end(), o.positions.size(), def);
  };
  // Keep per-vertex arrays aligned even if one side left an optional array empty.
  if (uv.size() != positions.size()) uv.resize(positions.size(), Eigen::Vector2f::Zero());
  if (colors.size() != positions.size()) colors.resize(positions.size(), Eigen::Vector3f::Ones());
  if (normals.size() != positions.size())
    normals.resize(positions.size(), Eigen::Vector3f(0, 0, 1));
  positions.insert(positions.end(), o.positions.begin(), o.positions.end());
  fill(normals, o.normals, Eigen::Vector3f(0, 0, 1));
  fill(colors, o.colors, Eigen::Vector3f::Ones());
  fill(uv, o.uv, Eigen::Vector2f::Zero());
  for (size_t i = 0; i < o.triangles.size(); ++i) {
    triangles.push_back(o.triangles[i] + Eigen::Vector3i::Constant(base));
    int16_t tx = i < o.texture.size() ? o.texture[i] : int16_t(-1);
    texture.push_back(tx >= 0 ? int16_t(tx + tex_base) : int16_t(-1));
    specular.push_back(i < o.specular.size() ? o.specular[i] : 0.f);
  }
  textures.insert(textures.end(), o.textures.begin(), o.textures.end());
}

void Mesh::transform(const Eigen::Matrix3f& R, const Eigen::Vector3f& t) {
  for (auto& p : positions) p = R * p + t;
  for (auto& n : normals) n = R * n;
}

}  // namespace mother::sim
