// model/mesh.hpp — the face mesh over the 64 points (paper §3.1), as data.
//
//   model::Topology topo = model::build_topology(mean_points);      // once, from the mean posture
//   std::vector<Eigen::Vector3d> v = model::mesh_vertices(topo, points);  // any posture
//   // v[0..63] = the 64 points; v[64..] = the interpolated lip vertices; quads and triangles
//   // index v.
//
// Lips: each lip is a 12 × 6 grid of quads (144 quads in all), columns along the mouth from
// the right corner (s = −1) to the left one (s = +1), rows across the lip from the outer
// contour (vermilion border) over the most anterior line to the inner contour (contact edge).
// Polynomial interpolation, after Revéret & Benoit (1998): along s, each contour is the corner
// blend L01(1−s)/2 + L02(1+s)/2 plus (1 − s²)·q(s), q a least-squares polynomial (degree ≤ 4)
// through the contour's own points at their nominal s (so every contour passes through both
// corners); across the lip, a quadratic through the three contours (outer t = 0, anterior ½, inner
// 1). Both steps are linear in the points: the lip vertices are a fixed matrix times the 30 lip
// points (`lip_weights`), so a renderer only needs a matrix product.
// Skin: a band of 39 triangles sews the lips' outer boundary (24 vertices) to the 15 beads
// nearest the mouth (zipper over the angle around the mouth centre); the rest is a Delaunay
// triangulation of the beads in a cylindrical unwrapping of the head-frame positions
// (vertical axis 60 mm behind the incisors), minus the triangles inside the sewn ring.
//
// Pitfalls: corner columns are degenerate quads (two corners coincide): draw them as triangles.
// The skin triangulation covers only where beads are (the speaker's left and the midline).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "model/points.hpp"

namespace mother::model {

inline constexpr int kMaxLipGrid = 64;  // most columns (rows) a model file's lip grid may have

struct Topology {
  int lip_cols = 12;                       // quads along each lip
  int lip_rows = 6;                        // quads across each lip
  Eigen::MatrixXd lip_weights;             // (extra vertices) × 30: extra = W · [L01..L30]
  std::vector<std::array<int, 4>> quads;   // lip quads (indices into mesh_vertices)
  std::vector<std::array<int, 3>> sewing;  // lip ↔ skin band
  std::vector<std::array<int, 3>> skin;    // bead triangulation
  int vertex_count() const { return kPoints + int(lip_weights.rows()); }
  // Sizes agree with one another (lip_cols ≥ 2 and lip_rows ≥ 1, lip_weights has
  // 2·(lip_cols−1)·(lip_rows+1) finite rows of 30, quads are exactly the 2 × lip_cols × lip_rows
  // lip grid that the renderers index by (lip, column, row)) and every cell indexes a vertex.
  // `why` names the model.yaml key ("topology.quads") and what was expected.
  bool check(std::string* why) const;
};

// Builds the topology from one posture (normally the mean), which must have every bead and
// lip point.
Topology build_topology(const PointSet& reference);

// 64 points then the interpolated lip vertices. Missing points give NaN vertices.
std::vector<Eigen::Vector3d> mesh_vertices(const Topology& t, const PointSet& points);

}  // namespace mother::model
