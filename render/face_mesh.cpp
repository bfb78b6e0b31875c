#include "render/face_mesh.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace mother::render {
namespace {

Eigen::Vector3d at(const std::vector<Eigen::Vector3d>& v, int i) { return v[size_t(i)]; }

// Outward direction of the face at g: away from a vertical axis 60 mm behind the incisors
// (the same cylinder model/mesh.cpp unwraps the skin on).
Eigen::Vector3d outward(const Eigen::Vector3d& g) { return {g.x() + 60, g.y(), 0}; }

Eigen::Vector3d normal(const std::vector<Eigen::Vector3d>& v, const std::array<int, 3>& t) {
  return (at(v, t[1]) - at(v, t[0])).cross(at(v, t[2]) - at(v, t[0]));
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& v, const std::array<int, 3>& t) {
  return (at(v, t[0]) + at(v, t[1]) + at(v, t[2])) / 3;
}

void flip(std::array<int, 3>* t) { std::swap((*t)[1], (*t)[2]); }

// Inside test of the point (y, z) against a polygon in the frontal (y, z) plane.
bool inside_yz(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& q) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d &a = poly[i], &b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

}  // namespace

FaceMesh FaceMesh::from_model(const model::FaceModel& m) {
  FaceMesh mesh;
  const model::Params zero = model::Params::Zero();
  const std::vector<Eigen::Vector3d> v0 = model::mesh_vertices(m.topology, m.points(zero));
  const int V = int(v0.size());
  mesh.vertex_mean.resize(3 * V);
  for (int i = 0; i < V; ++i) mesh.vertex_mean.segment<3>(3 * i) = v0[size_t(i)];
  mesh.vertex_basis.resize(3 * V, model::kParams);
  for (int k = 0; k < model::kParams; ++k) {
    model::Params e = zero;
    e[k] = 1;
    const std::vector<Eigen::Vector3d> vk = model::mesh_vertices(m.topology, m.points(e));
    for (int i = 0; i < V; ++i)
      mesh.vertex_basis.block<3, 1>(3 * i, k) = vk[size_t(i)] - v0[size_t(i)];
  }

  // Lip quads: one lip at a time, so that the whole lip grid is oriented by one majority vote
  // (its inner rows roll into the mouth, where "outward" is ill-defined per triangle).
  const int per_lip = int(m.topology.quads.size()) / 2;
  for (int l = 0; l < 2; ++l) {
    const size_t first = mesh.triangles.size();
    for (int q = l * per_lip; q < (l + 1) * per_lip; ++q) {
      const std::array<int, 4>& c = m.topology.quads[size_t(q)];
      // Degenerate corner quads (two coinciding corners): one triangle of the distinct three.
      int distinct[4], n = 0;
      for (int k = 0; k < 4; ++k) {
        bool dup = false;
        for (int j = 0; j < n; ++j) dup = dup || distinct[j] == c[k];
        if (!dup) distinct[n++] = c[k];
      }
      if (n < 3) continue;
      if (n == 3) {
        mesh.triangles.push_back({distinct[0], distinct[1], distinct[2]});
        continue;
      }
      const double ac = (at(v0, c[0]) - at(v0, c[2])).norm(),
                   bd = (at(v0, c[1]) - at(v0, c[3])).norm();
      if (ac <= bd) {
        mesh.triangles.push_back({c[0], c[1], c[2]});
        mesh.triangles.push_back({c[0], c[2], c[3]});
      } else {
        mesh.triangles.push_back({c[0], c[1], c[3]});
        mesh.triangles.push_back({c[1], c[2], c[3]});
      }
    }
    double vote = 0;
    for (size_t t = first; t < mesh.triangles.size(); ++t) {
      const Eigen::Vector3d nrm = normal(v0, mesh.triangles[t]);
      vote += nrm.dot(outward(centroid(v0, mesh.triangles[t])).normalized());
    }
    if (vote < 0)
      for (size_t t = first; t < mesh.triangles.size(); ++t) flip(&mesh.triangles[t]);
  }
  mesh.triangle_group.assign(mesh.triangles.size(), 0);
  auto add = [&](const std::vector<std::array<int, 3>>& tris, uint8_t group) {
    for (std::array<int, 3> t : tris) {
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      if (normal(v0, t).dot(outward(centroid(v0, t))) < 0) flip(&t);
      mesh.triangles.push_back(t);
      mesh.triangle_group.push_back(group);
    }
  };
  // The sewing band zips the lips' outer contour to the beads nearest the mouth; where there
  // are no beads (the speaker's right side) its triangles reach across the mouth to a midline
  // bead and would cover the lips and the opening (textured with whatever was behind them, and
  // hiding the lips and the mouth parts). Those are left out: seen from the front, their
  // centroid or an edge's midpoint falls inside the lips' outer contour.
  std::vector<Eigen::Vector2d> outer;
  {
    const int C = m.topology.lip_cols, R = m.topology.lip_rows;
    auto quad = [&](int l, int c) { return m.topology.quads[size_t((l * C + c) * R)]; };
    for (int c = 0; c < C; ++c) outer.push_back(at(v0, quad(0, c)[0]).tail<2>());
    outer.push_back(at(v0, quad(0, C - 1)[1]).tail<2>());
    for (int c = C - 1; c >= 1; --c) outer.push_back(at(v0, quad(1, c)[0]).tail<2>());
  }
  std::vector<std::array<int, 3>> sewing;
  for (const std::array<int, 3>& t : m.topology.sewing) {
    bool across = inside_yz(outer, centroid(v0, t).tail<2>());
    for (int k = 0; k < 3 && !across; ++k) {
      const int a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (a >= model::kBeads && b >= model::kBeads) continue;  // a lip contour edge: on the loop
      across = inside_yz(outer, (0.5 * (at(v0, a) + at(v0, b))).tail<2>());
    }
    if (!across) sewing.push_back(t);
  }
  add(sewing, 1);
  add(m.topology.skin, 2);
  return mesh;
}

void FaceMesh::vertices(const model::Params& p, std::vector<Eigen::Vector3f>* out) const {
  const int V = vertex_count();
  out->resize(size_t(V));
  const Eigen::VectorXd& mu = vertex_mean;
  const double* B = vertex_basis.data();  // column-major 3V × 6
  const Eigen::Index rows = vertex_basis.rows();
  for (int i = 0; i < V; ++i) {
    double x[3];
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index r = 3 * i + c;
      double s = mu[r];
      for (int k = 0; k < model::kParams; ++k) s += B[k * rows + r] * p[k];
      x[c] = s;
    }
    (*out)[size_t(i)] = Eigen::Vector3f(float(x[0]), float(x[1]), float(x[2]));
  }
}

}  // namespace mother::render
