// render/parts.hpp — the parts of the face the bead mesh does not cover but an open mouth shows:
// the upper teeth (rigid with the skull, at UT), the lower teeth (at LT, moved by the jaw
// kinematics) and a dark inner mouth closing the opening behind the inner lip contour. Plain
// data (vertices, triangles, a flat colour per triangle) that the CPU synthesis and the OpenGL
// renderer both draw.
//
//   render::FaceMesh mesh = render::FaceMesh::from_model(model);
//   render::MouthParts parts = render::MouthParts::build(model, mesh);   // once
//   std::vector<Eigen::Vector3f> v;
//   mesh.vertices(p, &v);
//   parts.pose(model, p, v);              // allocation-free: updates the parts' vertices
//   for (const render::Part* part : parts.all()) draw(part->vertices, part->triangles, ...);
//
// Geometry (head frame, mm): each arch is a band of `kArchSegments` quads along the parabola
// x = x_edge − 0.03 y² (|y| ≤ 0.4 × the mean mouth width, at most 26 mm), tooth-coloured from the
// cutting edge over 10 mm, then gum-coloured over 3 mm more (up for the upper arch, down for the
// lower one). The upper arch's edge is the model's mean UT; the lower one's is the jaw's rest LT,
// moved by JawKinematics::head_from_rest(p) together with the tongue, a low dome on the jaw's
// floor from 2.5 to 34 mm behind LT (triangles after the lower arch's, soft-tissue = gum
// coloured). The inner mouth is a cup: the inner lip contour (both lips' contact edges, a
// closed loop) pushed 1.5 mm back, a ring 24 mm further back shrunk only to 0.9 toward the
// opening's centre (so that, seen through the opening, its walls never hide the teeth or the
// tongue), and an apex 45 mm behind the centre — it follows the lips exactly and is hidden by
// them when the mouth is closed.
//
// Pitfalls: parts are double-sided (do not cull their back faces). Draw them with the face mesh
// in one depth-tested pass: the lips hide the cup's rim and the teeth's sides. Colours are BGR
// 0–255 (set_colours() replaces the defaults, e.g. by colours measured on training frames).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "model/face_model.hpp"
#include "render/face_mesh.hpp"

namespace mother::render {

struct Part {
  std::string name;                           // "upper_teeth", "lower_teeth", "inner_mouth"
  std::vector<Eigen::Vector3f> vertices;      // posed, head frame, mm
  std::vector<std::array<int, 3>> triangles;  // indices into vertices
  std::vector<Eigen::Vector3f> triangle_bgr;  // flat colour per triangle, BGR 0–255
};

struct MouthParts {
  static constexpr int kArchSegments = 16;
  Part upper_teeth, lower_teeth, inner_mouth;
  std::vector<Eigen::Vector3f> lower_rest;  // lower arch at the jaw's rest (p = 0)
  std::vector<int> inner_loop;              // face-mesh vertices of the inner lip contour (loop)

  // Parts for `model` (rest posture; call pose() before drawing another one).
  static MouthParts build(const model::FaceModel& model, const FaceMesh& mesh);
  // Moves the lower teeth by the jaw kinematics at p and the inner mouth onto the lips of
  // `face_vertices` (FaceMesh::vertices(p)). No allocation.
  void pose(const model::FaceModel& model, const model::Params& p,
            const std::vector<Eigen::Vector3f>& face_vertices);
  // Replaces the flat colours: teeth, gums, inner mouth (BGR 0–255).
  void set_colours(const Eigen::Vector3f& teeth, const Eigen::Vector3f& gums,
                   const Eigen::Vector3f& mouth);
  std::array<const Part*, 3> all() const { return {&upper_teeth, &lower_teeth, &inner_mouth}; }
  int triangle_count() const;
};

// Default colours (BGR): ivory teeth, pink gums, a dark red-brown mouth.
Eigen::Vector3f default_teeth_bgr();
Eigen::Vector3f default_gums_bgr();
Eigen::Vector3f default_mouth_bgr();

}  // namespace mother::render
