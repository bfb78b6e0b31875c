// render/avatar_mesh_overlay.hpp — the fitted mesh drawn over the camera view: the face mesh at
// the tracker's parameters and head pose, projected through the rig into both views of the
// camera frame, as the overlay points and edges of an AvatarUpdate (the avatar window draws
// them over its camera panel, beside the avatar).
//
//   render::MeshOverlay mo(mesh, rig);            // once: the mesh's unique edges
//   render::AvatarUpdate u;                       // (recycled by AvatarFeed::push)
//   mo.fill(result.params, result.camera_from_head, &u);
//   u.camera_bgr = frame;  feed.push(&u);
//
// Layout of u.overlay_px: the 64 model points (model/points.hpp order) in the direct view, the
// same in the mirror view, then the other mesh vertices (the interpolated lip vertices) direct,
// then mirror. u.overlay_dots = 128: only the 64 points get a dot in each view; every mesh edge
// is drawn as a segment in each view where both its ends project inside that view.
// Pixels are full-frame pixels of the unflipped camera frame (calib::Rig::project); a vertex
// not seen in a view (behind the camera or the mirror, outside the view's split rectangle) is
// NaN and its edges are left out.
//
// Pitfalls: fill() is allocation-free once u's vectors have grown (it reuses their capacity);
// not thread-safe (a scratch buffer): one MeshOverlay per producer thread. The mesh and the rig
// must outlive the MeshOverlay.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "calib/rig.hpp"
#include "model/face_model.hpp"
#include "render/avatar_feed.hpp"
#include "render/face_mesh.hpp"

namespace mother::render {

class MeshOverlay {
 public:
  MeshOverlay(const FaceMesh& mesh, const calib::Rig& rig);

  // Fills u->overlay_px, u->overlay_edges and u->overlay_dots (see the layout above).
  void fill(const model::Params& params, const Eigen::Isometry3d& camera_from_head,
            AvatarUpdate* u);

  int vertex_count() const { return mesh_.vertex_count(); }
  int edge_count() const { return int(edges_.size()); }  // unique edges of the mesh
  // Index in overlay_px of mesh vertex v in view 0 (direct) or 1 (mirror).
  int index(int v, int view) const;

 private:
  const FaceMesh& mesh_;
  const calib::Rig& rig_;
  int points_ = 0;                         // leading vertices that are the model points
  std::vector<std::array<int, 2>> edges_;  // unique edges, vertex indices, a < b
  std::vector<Eigen::Vector3f> v_;         // scratch: vertices, head frame
};

}  // namespace mother::render
