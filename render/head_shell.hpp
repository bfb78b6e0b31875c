// render/head_shell.hpp — the rest of the avatar's head: a generic skull-and-hair shell and a
// neck, fitted to the face mesh's size and placed just behind it, so that the measured face
// reads as a head and not as a mask.
//
//   render::HeadShell shell;
//   base::Status s = render::build_head_shell(face_mesh, &textures, {}, &shell);  // textures
//   // may be null (a default skin tone); shell.vertices (head frame, mm), shell.triangles
//   // (counter-clockwise seen from outside), shell.bgr per vertex (0–255)
//
// Geometry (head frame: +x forward, +y the speaker's left, +z up, mm). From the face mesh at
// p = 0: W = 2·max|y| of its vertices (the face's width), H its height (z range), z_top its
// highest vertex. The skull is an ellipsoid on the midline, semi-axes a_y = skull_width·W/2,
// a_x = skull_length·a_y, a_z = skull_height·H, its top skull_top·H above z_top; its centre is
// placed so that its surface meets the face's outline (face_outline: the median outline vertex
// inside the skull's outline lies on it), then gap_mm further back. The neck is an elliptic
// cylinder (neck_width·W/2 wide, neck_depth·that deep) under the skull's front half, from the
// skull's lower third down neck_length·H below the chin. The shell may pass in front of parts of
// the face in 3D (a real face is not an ellipsoid): the renderer draws it only where the face did
// not draw (render/gl_avatar.cpp: a stencil), so the face is always whole on top of it.
// Colours: skin — the median colour of the texture's skin (non-lip) triangles
// where its direct view saw them (TextureSet::textures[0]), or `skin_bgr` without textures —
// and hair above the hairline (hairline·H below z_top at the front, rising towards the back,
// over the back of the skull); blended over hair_blend_mm.
// Why so simple: the paper's model covers the face only; any generic head is a guess, and a
// smooth neutral shell behind the measured face reads as a head without competing with it.
// Pitfalls: the shell does not move with the six parameters (the jaw opens inside the face);
// the CPU synthesis does not draw it (the window and the OpenGL offscreen renderer do).
// Threads: no shared state.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "render/face_mesh.hpp"
#include "render/texture.hpp"

namespace mother::render {

struct HeadShellOptions {
  double skull_width = 1.12;   // a_y ÷ (W/2), 0.8–1.6: the skull a little wider than the face
  double skull_length = 1.30;  // a_x ÷ a_y, 0.8–2 (adult heads: length ≈ 1.3 × breadth)
  double skull_height = 0.62;  // a_z ÷ H, 0.3–1.2
  double skull_top = 0.22;     // the skull's top above the face's highest vertex, × H, 0–1
  double gap_mm = 1.5;         // the skull's surface behind the face's outline by this, mm, 0–20
  double neck_width = 0.62;    // the neck's width ÷ W, 0.3–1
  double neck_depth = 1.1;     // its depth ÷ its width, 0.5–2
  double neck_length = 0.45;   // below the chin, × H, 0–2
  double hairline = 0.10;      // below the face's top at the front, × H, 0–1
  double hair_blend_mm = 6;    // skin-to-hair blend, mm, 0–50
  int rings = 36, segments = 64;         // tessellation of the skull (latitude, longitude), 8–256
  Eigen::Vector3f hair_bgr{38, 48, 66};  // a dark brown, BGR 0–255
  Eigen::Vector3f skin_bgr{120, 150, 200};  // without textures, BGR 0–255
  bool check(std::string* why) const;
};

struct HeadShell {
  std::vector<Eigen::Vector3f> vertices;  // head frame, mm
  std::vector<Eigen::Vector3f> normals;   // unit, outward
  std::vector<Eigen::Vector3f> bgr;       // per vertex, 0–255
  std::vector<std::array<int, 3>> triangles;
  Eigen::Vector3f skin_bgr{0, 0, 0};      // the skin colour used
  Eigen::Vector3d skull_centre{0, 0, 0};  // mm
  Eigen::Vector3d skull_axes{0, 0, 0};    // a_x, a_y, a_z, mm
};

// The face's outline (and the rims of its holes): per vertex, 1 when an edge only one triangle
// uses touches it, except the lips' vertices (the mouth opening is not an outline).
std::vector<uint8_t> face_outline(const FaceMesh& face);

// EINVAL for bad options, kBadInput for an empty or non-finite mesh.
base::Status build_head_shell(const FaceMesh& face, const TextureSet* textures,
                              const HeadShellOptions& options, HeadShell* out);

// The shell as unshared triangle corners for a renderer: 9 floats of position (mm) and 9 of
// colour (RGB 0–1) per triangle appended to *pos and *rgb, the colour shaded under a light fixed
// to the head as GlAvatarOptions::light shades the face (light 0: unshaded; light_in_head
// towards the light, x > 0). Returns the triangles appended.
int shell_triangle_arrays(const HeadShell& shell, float light, const Eigen::Vector3f& light_in_head,
                          std::vector<float>* pos, std::vector<float>* rgb);

}  // namespace mother::render
