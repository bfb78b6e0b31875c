// render/avatar_outline.hpp — a clean border for the avatar face: the holes of the mesh closed,
// and the notches of its outline, seen from the front, filled with triangles.
//
// fill_holes: every loop of border edges — directed edges whose reverse no triangle has, followed
// through a vertex where two loops touch by turning round it through its triangles — except the
// outline (the longest), the mouth opening (lip vertices only) and loops through one vertex
// twice, of at most max_edges edges and a quarter of all border edges' length,
// is filled by a fan from its first vertex, wound against the border so the new triangles face
// the same way as their neighbours (the half face's nasolabial slits and their mirror images).
//
// fill_outline_pockets:
// Input: the mesh's triangles and, per vertex, its frontal position (the head frame's y and z at
// the mean posture, mm); per vertex a flag for vertices whose border edges are not the outline
// (the lips': the mouth opening). Output: the triangles that fill the outline's pockets — the
// regions between the outline and its convex hull — wound like their neighbours, using the
// mesh's vertices only (no vertex is added, so the model stays linear in its parameters and
// every texture keeps its coordinates).
//
//   render::BorderFill fill = render::fill_outline_pockets(frontal, triangles, lip, {});
//   for (size_t k = 0; k < fill.triangles.size(); ++k) add(fill.triangles[k], fill.across[k]);
//
// The outline is every border edge (a directed edge whose reverse no triangle has, used once)
// without a skipped vertex. Between two neighbours on its convex hull the outline runs along a
// path of border edges; when that path has corners between them (a pocket: the forehead's
// notch on the midline, the chin's), the polygon of the path and the hull's chord is cut into
// ears. A pocket is left as it is when it is deeper than max_depth_mm (then it is a shape, not a
// notch), longer than max_edges, shallower than min_depth_mm (a sliver), or when any other
// vertex of the mesh lies inside it (the mesh folds over it in this view).
//
// Why: the measured half face ends where the speaker's last beads are, so its mirrored outline
// has notches at the midline (between the forehead's beads, under the chin) and kinks along the
// jaw. Filling them to the hull gives the face a convex, clean border in front of the head
// shell. The fill's texture is the image between its corners (each corner samples the texture
// where the camera saw it; a corner on the mirrored half samples its source's place, so a
// pocket across the midline is textured by the border's texture stretched across it, as the
// seam notches are).
// Pitfalls: the pockets are found once, at the mean posture; at other postures the fill moves
// with its corners. A face seen from the front only: the hull is taken in the y–z plane.
// Threads: a pure function.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace mother::render {

struct OutlineOptions {
  double max_depth_mm = 25;   // deepest pocket filled (the farthest corner from the chord), mm,
                              // [0, 100]; 0 fills nothing. The forehead notch of the corpus's
                              // face is 13 mm deep; deeper ones are the face's shape
  double min_depth_mm = 0.3;  // shallower pockets are left (slivers along a straight border),
                              // mm, [0, max_depth_mm]
  int max_edges = 16;         // longest pocket path, border edges, [2, 64]
  bool check(std::string* why) const;
};

struct BorderFill {
  std::vector<std::array<int, 3>> triangles;  // new triangles (mesh vertex indices)
  std::vector<int> across;   // per new triangle: the mesh triangle across its hole's or pocket's
                             // first edge (whose texture flags it takes)
  int filled = 0;            // holes or pockets filled
  int skipped = 0;           // pockets left (too deep, too long, folded over)
  int outline_vertices = 0;  // corners of the outline (border edges' ends, skipped ones out)
  int hull_vertices = 0;     // of them on the convex hull
  double deepest_mm = 0;     // deepest pocket filled, mm
};

// `pos` (mm) and `lip` have one entry per vertex; triangles index into them.
BorderFill fill_holes(const std::vector<Eigen::Vector3d>& pos,
                      const std::vector<std::array<int, 3>>& triangles,
                      const std::vector<uint8_t>& lip, int max_edges = 16);

// The vertices of the outer outline: the ends of the outline's border edges (as for the pockets)
// connected over border edges to a vertex of its frontal convex hull — the face's outer border,
// without border edges inside it (a lip contour's sewing, folds of the measured mesh).
std::vector<uint8_t> outer_outline_vertices(const std::vector<Eigen::Vector2d>& frontal,
                                            const std::vector<std::array<int, 3>>& triangles,
                                            const std::vector<uint8_t>& skip);

// `frontal` and `skip` have one entry per vertex; triangles index into them.
BorderFill fill_outline_pockets(const std::vector<Eigen::Vector2d>& frontal,
                                const std::vector<std::array<int, 3>>& triangles,
                                const std::vector<uint8_t>& skip, const OutlineOptions& options);

}  // namespace mother::render
