// render/gl_avatar.hpp — the OpenGL renderer of the talking head: the face mesh textured with
// the blended training textures (morphing on the GPU), the teeth, jaw and dark inner mouth
// (render/parts.hpp) moved by the jaw kinematics, an optional camera panel at the right with
// the tracker's fitted points, and the 2D overlay — all into an offscreen framebuffer that a
// window blits to the screen and screenshots/videos read back.
//
//   // a GL 3.3 context is current (render::GlContext)
//   std::unique_ptr<render::GlAvatarRenderer> r;
//   base::Status s = render::GlAvatarRenderer::create(model, mesh, textures, camera,
//                                                        {.textures = 5}, &r);
//   r->draw(params, &overlay);      // overlay in framebuffer pixels, may be null
//   cv::Mat bgr;  r->read(&bgr);    // CV_8UC3, top row first
//
// Textures on the GPU: per training texture one atlas (its direct crop and its mirror crop side
// by side); each mesh triangle takes, per texture, the direct-view crop where that texture saw
// the triangle in the direct view, else the mirror one, else none (the same rule as the CPU
// synthesis' direct view). Triangles are drawn unshared (3 vertices each) so this choice is
// per triangle; per vertex and texture the attribute is (s·z, t·z, z, seen) with z the source
// camera's depth of the vertex. The GPU interpolates attributes linearly in the target
// surface's barycentrics b (perspective-correct), so the fragment shader's (Σbₖzₖsₖ)/(Σbₖzₖ) is
// exactly where the surface point projects in the source image: together the
// morphing S(M, [Mᵢ, Tᵢ]). Blending: αᵢ (render/blend.hpp) renormalised over the textures that
// saw the triangle; a triangle no texture saw is not drawn (as in the CPU synthesis).
//
// Pitfalls: the renderer's GL objects belong to the current context: destroy it before the
// context. The picture is the avatar camera's (render/avatar_camera.hpp); set_mirror() flips it.
// Threads: GL: only the thread whose context is current (with GLFW, the main thread).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/face_model.hpp"
#include "render/avatar_camera.hpp"
#include "render/avatar_overlay.hpp"
#include "render/face_mesh.hpp"
#include "render/texture.hpp"

namespace mother::render {

struct GlAvatarOptions {
  int textures = 5;                            // blended textures: 1 (neutral only) or up to 5
  Eigen::Vector3f background_bgr{48, 40, 36};  // clear colour, BGR 0–255
  int panel_width = 0;                         // camera panel at the right, pixels (0: none)
  // Shading under one light, fixed to the head: colour × (1 − light + light · max(0, n·l) / l_x)
  // (capped at 1.25 before the mix), n the posed vertex normal, l towards the light. A normal
  // facing the camera keeps the texture's colour; the cheeks' sides, under the nose and chin
  // darken, so the shape reads. 0: unlit (the captured textures' own shading only, as the CPU
  // synthesis draws); more: stronger relief, but the textures already hold the capture's light.
  float light = 0.0f;                         // the key light's share, 0..1
  Eigen::Vector3f light_in_head{1, 0, 0.6f};  // towards the light, head frame (x > 0): above
                                              // the camera, on the midline (keeps symmetry)
  bool head = false;  // the generic skull, hair and neck behind the face (render/head_shell.hpp;
                      // the window's and the offscreen renderer's default); false: the face only
  bool check(std::string* why) const;
};

class GlAvatarRenderer {
 public:
  // The model, mesh and textures must outlive the renderer. Needs a current GL 3.3 context.
  static base::Status create(const model::FaceModel& model, const FaceMesh& mesh,
                             const TextureSet& textures, const AvatarCamera& camera,
                             const GlAvatarOptions& options,
                             std::unique_ptr<GlAvatarRenderer>* out);
  ~GlAvatarRenderer();
  GlAvatarRenderer(const GlAvatarRenderer&) = delete;
  GlAvatarRenderer& operator=(const GlAvatarRenderer&) = delete;

  // Framebuffer size: avatar camera width + panel width, by the camera height.
  int width() const;
  int height() const;
  void set_mirror(bool mirror);
  bool mirror() const;
  // The camera panel's picture (uploaded now; letterboxed into the panel). Empty: panel cleared.
  void set_panel_image(const cv::Mat& bgr);
  // Where a pixel of the panel image lands in the framebuffer (for overlay points).
  Eigen::Vector2f panel_pixel(const Eigen::Vector2f& image_px) const;

  // Renders posture `params` (and the overlay on top) into the framebuffer.
  void draw(const model::Params& params, const Overlay* overlay);
  // Reads the framebuffer back: CV_8UC3 BGR, top row first.
  void read(cv::Mat* bgr) const;
  // Copies the framebuffer to the window's (default) framebuffer of the given size (scaled).
  void present(int window_width, int window_height) const;
  // Blending weights of the last draw (one per texture used).
  const std::vector<float>& alpha() const;

 private:
  struct Impl;
  explicit GlAvatarRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mother::render
