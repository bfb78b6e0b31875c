// render/gltf_export.hpp — the model as a glTF 2.0 binary (.glb) that 3D tools open: the neutral
// face mesh, its six parameters as six morph targets, the neutral texture, the mouth parts and,
// optionally, an animation of the morph weights and the head pose.
//
//   render::TextureSet set;                               // optional (nullptr: untextured)
//   base::Status s = render::TextureSet::load("model.yaml", &set);
//   std::vector<render::GltfKeyframe> anim;               // empty: no animation
//   anim.push_back({0.0, params, camera_from_head});      // one per tracked frame
//   render::GltfExportReport rep;
//   s = render::export_glb(model, &set, anim, {}, "head.glb", &rep);
//
// What the file holds (one scene, one node "head" with one mesh "face"):
// - primitives of the face mesh — by default the avatar face (render/avatar_face.hpp: the
//   measured half mirrored about the mid-sagittal plane, welded on the seam, its textures'
//   beads inpainted and make-up recoloured; GltfExportOptions::avatar_face = false: the half
//   FaceMesh::from_model as measured) at p = 0 — sharing one POSITION, NORMAL and
//   six morph-target accessors, so the file's face has exactly the mesh's vertices; one
//   primitive per view of the texture atlas (see below) with its own TEXCOORD_0;
// - the mouth parts (render/parts.hpp: upper and lower teeth with the tongue, the inner mouth),
//   one primitive per part and flat colour (baseColorFactor, no texture), with their own morph
//   targets. The face and the inner mouth are linear in the parameters, so their targets are
//   exact; the lower teeth turn about the jaw's condyle axis (JawKinematics), a rotation the
//   targets only linearise (report.lower_teeth_linear_error_mm says by how much at ±3). Each
//   target also moves the normals (NORMAL target = the vertex normals' change at parameter 1);
// - mesh.extras.targetNames = model::parameter_names() (the convention three.js and Blender's
//   importer read); weight i = parameter i in corpus standard deviations (±3 spans the
//   training range): target i = the vertex displacement for parameter i = 1. Weights are
//   negative as often as positive and reach ±5: glTF and three.js take any weight, Blender
//   clamps a shape key to its slider range, which its importer sets from the first keyframe
//   only (widen them after import: docs/notes/avatar.md);
// - texture: the neutral texture (TextureSet::textures[0], the one nearest the mean posture)
//   as one PNG atlas, its direct crop and its mirror crop side by side (each with a 1-pixel
//   replicated border, as render/gl_avatar.cpp's atlas; padded to power-of-two sides by
//   replicating the edges, so every viewer can mipmap it). Each triangle takes the direct crop
//   where the neutral texture saw it in the direct view, else the mirror crop, else — a
//   triangle the neutral texture saw in neither view — the direct crop's projection when all
//   its corners have one (its colour is then of whatever hid it), else it is left out.
//   Why one texture and not the paper's five blended by posture: glTF has no posture-dependent
//   texture blending, and at p = 0 the blend is dominated by the neutral texture
//   (report.neutral_weight, its αᵢ share at p = 0: 0.80 on the corpus fixture); baking the
//   blend at p = 0 would change a fifth of the colour for a re-rasterisation into a new atlas
//   and would mix five captures' beads and lighting. One real capture stays sharp;
// - with keyframes: one animation "track" with LINEAR samplers on one time accessor:
//   the node's weights (the six parameters), rotation and translation.
//
// Coordinates. mother's head frame is +x forward, +y the speaker's left, +z up, mm; glTF is
// right-handed, +Y up, metres, and an asset's front faces +Z (its left is +X). So
//   X_gltf = y_head / 1000,  Y_gltf = z_head / 1000,  Z_gltf = x_head / 1000
// a cyclic permutation P of the axes (a proper rotation: windings and handedness are kept)
// times 0.001. A rotation R in the head frame becomes P R Pᵀ. The head node's pose over time is
// the head's motion relative to the first keyframe: world_from_head(t) =
// camera_from_head(t₀)⁻¹ · camera_from_head(t) (so the avatar starts at the origin, facing +Z,
// and the camera, which the tracker measured from, is not in the file); the node's origin is
// the head frame's, the upper incisors' edge, so tools turn the head about it. Times are seconds
// from the first keyframe (float32 would lose milliseconds on raw driver timestamps).
//
// Pitfalls: texture coordinates are interpolated linearly over each triangle (glTF), where
// render/gl_avatar.cpp projects perspective-correctly from the source camera; on triangles of a
// few mm seen from ~0.5 m the difference is well under a texel. The avatar face is still only the
// face: no skull, neck, hair or eyes.
// Keyframe times must increase strictly (kBadInput naming the keyframe otherwise).
// Threads: no shared state; any thread may call these.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/face_model.hpp"
#include "render/texture.hpp"

namespace mother::render {

struct GltfExportOptions {
  bool mouth_parts = true;  // the teeth, tongue and inner mouth (false: the face mesh alone)
  bool avatar_face = true;  // the symmetric face with cleaned textures (render/avatar_face.hpp:
                            // what `mother view` shows); false: the half face as measured,
                            // beads and make-up in its texture (what the tracker synthesises)
  float roughness = 0.7f;   // PBR roughness of every material, 0..1 (skin ~0.6–0.8)
  bool check(std::string* why) const;
};

// One animation keyframe (e.g. one tracked frame).
struct GltfKeyframe {
  double time_s = 0;                                                   // seconds, any origin
  model::Params params = model::Params::Zero();                        // the morph weights
  Eigen::Isometry3d camera_from_head = Eigen::Isometry3d::Identity();  // mm
};

// What was written, for the command's summary and the tests.
struct GltfExportReport {
  bool avatar_face = false;    // the symmetric, cleaned face (else the measured half)
  int face_vertices = 0;       // = the exported FaceMesh's vertex_count()
  int face_triangles = 0;      // written (direct + mirror + unseen-but-projected)
  int triangles_direct = 0;    // textured from the direct crop
  int triangles_mirror = 0;    // from the mirror crop
  int triangles_unseen = 0;    // seen in no view by the neutral texture, kept (direct crop)
  int triangles_left_out = 0;  // no texture coordinates at all (or degenerate)
  int part_triangles = 0;      // teeth, tongue and inner mouth
  double lower_teeth_linear_error_mm = 0;  // max |pose(±3 eᵢ) − linear targets| over i
  double neutral_weight = 1;               // αᵢ share of the neutral texture at p = 0
  bool textured = false;
  int keyframes = 0;
  double duration_s = 0;
  size_t bytes = 0;  // size of the .glb
};

// Builds the .glb in memory. textures may be nullptr or empty (the face gets a flat skin
// colour). kBadInput when a keyframe is not finite or times do not increase strictly.
base::Status build_glb(const model::FaceModel& model, const TextureSet* textures,
                       const std::vector<GltfKeyframe>& keyframes, const GltfExportOptions& options,
                       std::vector<uint8_t>* glb, GltfExportReport* report = nullptr);

// build_glb, then writes `path` (errno-style errors naming it).
base::Status export_glb(const model::FaceModel& model, const TextureSet* textures,
                        const std::vector<GltfKeyframe>& keyframes,
                        const GltfExportOptions& options, const std::string& path,
                        GltfExportReport* report = nullptr);

// The axis change and scale above, for a point of the head frame (mm) → glTF (m).
Eigen::Vector3f gltf_from_head_point(const Eigen::Vector3d& x_in_head);

}  // namespace mother::render
