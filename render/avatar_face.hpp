// render/avatar_face.hpp — the avatar's face: the measured half face completed by symmetry about
// the mid-sagittal plane, with textures cleaned of the green beads and the blue lip make-up.
// For the avatar's look only (`mother view`, `mother track --view`); the tracker's synthesis
// keeps the half mesh and the real textures.
//
//   render::FaceMesh half = render::FaceMesh::from_model(model);
//   render::AvatarFace face;
//   base::Status s = render::build_avatar_face(model, half, textures, {}, &face);
//   // face.mesh / face.textures go wherever a (mesh, textures) pair goes: GlAvatarRenderer,
//   // Synthesizer, MouthParts::build — the half's vertices keep their indices.
//
// Mesh (head frame: the plane is y = 0). The full mesh's vertices are the half's, same indices
// (so blending, which reads the first 64, and the mouth parts, which read the lip vertices, are
// unchanged), then one vertex per mirrored vertex. Per half-mesh vertex its mirror is:
//  - a lip vertex (the lips are measured whole, corner to corner): its partner in the lip grid,
//    column c ↔ lip_cols − c (the middle column is its own mirror);
//  - a bead (or UT/LT): itself when |y| < seam_tolerance_mm at the mean posture (welded on the
//    seam), else a new vertex with y negated in the mean and in the basis (still linear in the
//    parameters: vertices(p) = mean + basis · p).
// Triangles: the lip quads stay as they are; the sewing band and the skin keep the triangles
// whose centroid (mean posture) has y ≥ 0 and drop the others (the few right-side sewing
// triangles the half mesh has), and each kept one is mirrored with its winding flipped, unless
// it lies on the seam (all three corners their own mirrors). A mirrored triangle's corners are
// new vertices — even where the mirror is a lip vertex (then placed exactly on it) — because a
// mirrored corner samples the texture at the *original* corner's texture coordinates: the
// texture is blended across the seam by construction (seam vertices are shared, same uv).
// Seam notches: where the half's border leaves a seam vertex over (up to four) vertices within
// notch_width_mm of the midline — to the next seam vertex, or out to the outline — the two
// halves would touch only at the seam vertex; a strip of triangles between that border chain
// and its mirror image closes the diamond- or V-shaped hole (the border's texture, stretched
// across the midline). So does every medial border edge — nothing of the half lies between it
// and the midline, seen from the front — whatever the gap's width (a speaker whose beads leave
// the nose's ridge bare). Holes (render/avatar_outline.hpp): the other border loops — not the
// outline, not the mouth opening, of at most 16 edges — are filled by a fan of triangles, so the
// half's slits beside the nose and their mirror images are closed. The outline: its notches seen
// from the front (the forehead's on the midline, the chin's, kinks along the jaw) are filled to
// its convex hull, for a clean border.
//
// Textures (`clean_textures`, also applied by build_avatar_face): per texture view,
//  - beads: a disc of the bead's image radius (bead_diameter_mm at the view's px/mm, measured
//    from the crop's seen triangles) + bead_margin_px around every bead seen in the view, grown
//    by the greenish pixels near it, is inpainted (a harmonic fill from the disc's surroundings);
//    and so is every other blob of bead green over the seen triangles no larger than a bead at
//    twice its size (with its rim): beads the model does not place — a camera-only model leaves
//    out beads it never named — are cleaned too;
//  - lips: inside the seen lip triangles (dilated by lip_margin_px), pixels with blueness
//    (b − max(r,g))/(r+g+b) ≥ min_blueness take the chroma of `lip_bgr` (CIE Lab a*, b*), their
//    own lightness kept (so the shading stays); from min_blueness/2 up the change fades in, and
//    its weight is spread by a small blur for a soft edge. Teeth, tongue and the inner mouth are
//    not in the lip triangles (and not blue): untouched.
// Triangles both views saw, the direct one edge-on (cosine < grazing_cos, from their image
// area), whose colour in the mirror view is nearer that view's skin (median chroma) than in the
// direct view, are drawn from the mirror view, its crop's colours levelled to the direct crop's
// (a gain per channel): the jaw's sides, where the direct view's texture is a smear or the wall
// behind the speaker (the measured mesh reaches past the face's silhouette).
// Triangles a texture saw in neither view (fill_unseen) take that texture's direct projection.
// Last, the wall still showing in the outer outline's triangles is filled (clean_border, below).
// The texture work is in render/avatar_clean.cpp. The result is a copy in memory; the model's files
// stay as they are (the tracker needs them).
//
// Pitfalls: the mirrored half of a face is the measured half's mirror image, asymmetries
// included (a lopsided smile is mirrored too). A model without beads or make-up (natural
// models) keeps its own colours: nothing is green or blue enough to be touched.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/face_model.hpp"
#include "render/avatar_outline.hpp"
#include "render/face_mesh.hpp"
#include "render/texture.hpp"

namespace mother::render {

struct AvatarFaceOptions {
  double seam_tolerance_mm = 2.0;  // beads with |y| below this are on the seam (welded, their
                                   // own mirror), mm, (0, 10]; the corpus's midline beads are
                                   // within 0.5 mm, the nearest off-midline ones ≥ 8 mm away
  double notch_width_mm = 15;      // a border chain between two seam vertices whose vertices
                                   // stay within this of the midline is a notch to close, mm
  bool fill_unseen = true;         // draw triangles a texture saw in neither view (under the
                                   // nose) from its direct projection; false: left out (holes)
  bool clean = true;               // inpaint the beads, recolour the make-up
  double bead_diameter_mm = 5;     // upper bound of the beads' size (the paper's 2–5 mm), mm
  double bead_margin_px = 2;       // added to the bead's image radius, pixels (blur, halo)
  double min_blueness = 0.12;      // model/lips.hpp LipOptions::min_blueness: make-up above it
  double lip_margin_px = 3;        // the lip region's dilation, pixels (contour, soft edge)
  OutlineOptions outline;          // the outline's notches filled (render/avatar_outline.hpp)
  double grazing_cos = 0.5;        // a triangle the direct view saw more edge-on than this
                                   // (cosine of its normal to the line of sight, by its image
                                   // area) is drawn from the mirror view when it looks more like
                                   // skin there, [0, 1); 0: the direct view wherever it saw
  double background_chroma = 12;   // along the outline, a pixel is the wall behind the speaker
                                   // when its chroma (CIE a*, b*) is farther than this from the
                                   // view's median skin and it connects to outside the face,
                                   // [0, 100], 0: off; a grey wall is ~15 from the fixtures' skin
  Eigen::Vector3f lip_bgr{98, 104, 181};  // natural lip colour, BGR 0–255: a muted rose
                                          // (sRGB 181, 104, 98), only its chroma is used
  bool check(std::string* why) const;
};

struct AvatarFaceStats {
  int half_vertices = 0, half_triangles = 0;
  int seam_vertices = 0;           // beads welded on the seam (+ the lips' middle column)
  int added_vertices = 0;          // vertices of the mirrored triangles
  int dropped_triangles = 0;       // right-side sewing/skin triangles of the half mesh
  int mirrored_triangles = 0;      // added by mirroring
  int seam_triangles = 0;          // kept, not mirrored: all three corners on the seam
  int crossing_triangles = 0;      // kept ones with a corner beyond the seam (y < −tolerance)
  int seam_notches = 0;            // border edges whose gap to their mirror image is closed
  int seam_fill_triangles = 0;     // triangles closing them
  int holes_closed = 0;            // other holes of the mesh (the half's nasolabial slits, ...)
  int hole_fill_triangles = 0;     // triangles closing them
  int outline_pockets = 0;         // notches of the outline filled to its convex hull (frontal)
  int outline_pockets_left = 0;    // pockets not filled (too deep, too long, folded over)
  double outline_deepest_mm = 0;   // deepest pocket filled, mm
  int outline_fill_triangles = 0;  // triangles filling them
  int squarer_view = 0;  // (texture, triangle) pairs drawn from the mirror view, which saw them
                         // more squarely than the grazing direct view
  int border_pixels_filled = 0;  // wall pixels filled in the outline's triangles (clean_border)
  int unseen_filled = 0;         // (texture, triangle) pairs drawn from the direct projection
  int beads_inpainted = 0;       // bead discs, over all texture views
  int unplaced_green_blobs = 0;  // bead-green blobs inpainted that no bead of the model placed
  int inpainted_pixels = 0;      // over all texture views
  int recoloured_pixels = 0;     // lip pixels whose chroma changed (weight > 0)
};

struct AvatarFace {
  FaceMesh mesh;            // the full mesh (see the header comment)
  std::vector<int> source;  // per vertex: the half-mesh vertex whose texture coordinates it uses
  std::vector<int> triangle_source;    // per triangle: the half-mesh triangle it copies
  std::vector<uint8_t> triangle_kind;  // per triangle: 0 the half's, 1 a mirror image,
                                       // 2 closing a seam notch, 3 closing a hole,
                                       // 4 filling a pocket of the outline
  TextureSet textures;  // cleaned crops; per-vertex/per-triangle entries for the full mesh
  AvatarFaceStats stats;
};

// The symmetric mesh and its textures. kBadInput when the texture set does not fit the mesh
// (per-vertex or per-triangle sizes), EINVAL for bad options.
base::Status build_avatar_face(const model::FaceModel& model, const FaceMesh& half,
                               const TextureSet& textures, const AvatarFaceOptions& options,
                               AvatarFace* out);

// kBadInput when `set` does not fit `mesh` (per-vertex or per-triangle sizes), naming the texture.
base::Status check_texture_fit(const FaceMesh& mesh, const TextureSet& set);

// The wall behind the speaker inside the outline's triangles (a large triangle that reaches past
// the jaw's silhouette): in each view, pixels of the triangles drawn from it that touch the outer
// outline (a corner on it: render/avatar_outline.hpp outer_outline_vertices) whose chroma is
// farther than background_chroma from the view's median skin, and that connect through such pixels
// to outside every triangle, are filled from the skin beside them. `mesh` is the full mesh; `set`
// its textures (build_avatar_face calls it last).
base::Status clean_border(const FaceMesh& mesh, const AvatarFaceOptions& options, TextureSet* set,
                          AvatarFaceStats* stats);

// Cleans `set`'s crops in place (beads inpainted, make-up recoloured), on the half mesh it was
// captured on; `stats` (may be null) gets the counts.
base::Status clean_textures(const FaceMesh& half, const AvatarFaceOptions& options, TextureSet* set,
                            AvatarFaceStats* stats);

}  // namespace mother::render
