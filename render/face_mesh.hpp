// render/face_mesh.hpp — the model's mesh as triangles, with vertices linear in the parameters.
//
//   render::FaceMesh mesh = render::FaceMesh::from_model(model);
//   std::vector<Eigen::Vector3f> v;
//   mesh.vertices(params, &v);                  // head frame, mm; allocation-free once sized
//   // v[mesh.triangles[t][0..2]] are triangle t's corners
//
// Triangles: every lip quad split in two along its shorter diagonal on the mean posture (the
// degenerate corner quads give one triangle), then the sewing triangles, then the skin. Sewing
// triangles that reach across the mouth (where the speaker's right side has no beads, the
// band joins the lip contour to a midline bead over the lips and the opening; seen from the
// front their centroid or a bead edge's midpoint lies inside the lips' outer contour) are
// left out: they would cover the lips and hide the mouth parts.
// Vertices are model::mesh_vertices' (64 points, then the interpolated lip vertices); since
// they are a fixed linear map of the 64 points, which are linear in the parameters,
// vertices(p) = vertex_mean + vertex_basis · p exactly.
//
// Pitfalls: the mesh covers only the face where beads are (front and the speaker's left side),
// plus the lips; the inner mouth, teeth and jaw are separate parts (see render/parts.hpp).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "model/face_model.hpp"

namespace mother::render {

struct FaceMesh {
  std::vector<std::array<int, 3>> triangles;  // indices into the vertices
  std::vector<uint8_t> triangle_group;        // 0 lip quad half, 1 sewing, 2 skin
  Eigen::VectorXd vertex_mean;                // 3V: x0 y0 z0 x1 … (head frame, mm)
  Eigen::MatrixXd vertex_basis;               // 3V × 6: mm per unit of each parameter

  int vertex_count() const { return int(vertex_mean.size() / 3); }
  static FaceMesh from_model(const model::FaceModel& model);
  void vertices(const model::Params& p, std::vector<Eigen::Vector3f>* out) const;
};

}  // namespace mother::render
