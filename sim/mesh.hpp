// sim/mesh.hpp — the simulator's triangle meshes: what the virtual speaker produces and the
// simulator's own renderer draws. (sim/ never uses model/, render/ or tracker/ types.)
//
//   sim::Mesh m;
//   m.positions = {...};            // mm, in the frame the mesh is posed in (e.g. head frame)
//   m.triangles = {{0, 1, 2}};      // counter-clockwise seen from outside
//   m.compute_normals();            // smooth per-vertex normals from the triangles
//
// Colour of a surface point = interpolated vertex `color` × texture(uv) when the triangle has a
// texture (textures[tex]), else the vertex colour alone. Colours are linear RGB in [0, 1].
// Pitfalls: every per-vertex array has positions.size() entries (uv may be empty when no
// triangle is textured); per-triangle arrays have triangles.size() entries.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace mother::sim {

struct Mesh {
  // Per vertex.
  std::vector<Eigen::Vector3f> positions;  // mm
  std::vector<Eigen::Vector3f> normals;    // unit, outward
  std::vector<Eigen::Vector3f> colors;     // linear RGB albedo in [0, 1]
  std::vector<Eigen::Vector2f> uv;         // texture coordinates in [0, 1] (x right, y down)
  // Per triangle.
  std::vector<Eigen::Vector3i> triangles;  // vertex indices, CCW from outside
  std::vector<int16_t> texture;            // index into textures, or -1 for none
  std::vector<float> specular;             // specular strength 0 (matte) .. 1 (glossy)
  // Shared images, CV_32FC3 linear RGB in [0, 1] (B,G,R channel order as OpenCV stores it).
  std::vector<cv::Mat> textures;

  size_t vertex_count() const { return positions.size(); }
  size_t triangle_count() const { return triangles.size(); }
  // Recomputes normals as area-weighted averages of the adjacent faces.
  void compute_normals();
  // Appends `other` (re-indexing its triangles and textures).
  void append(const Mesh& other);
  // Applies x' = R x + t to positions and R to normals.
  void transform(const Eigen::Matrix3f& R, const Eigen::Vector3f& t);
};

}  // namespace mother::sim
