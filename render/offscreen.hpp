// render/offscreen.hpp — renders the avatar without a visible window: single pictures, PNG
// frames or a video (with the speech's audio), for reports, `mother view --video/--screenshot`
// and `mother say`.
//
//   render::OffscreenOptions o;                      // 640×480, mirrored, 5 textures, bars
//   std::unique_ptr<render::OffscreenRenderer> r;
//   base::Status s = render::OffscreenRenderer::create(model, textures, o, &r);
//   cv::Mat img;  s = r->render(params, &img);       // CV_8UC3
//   s = render::render_video(*r, seq, 25, pcm, 22050, "say.mp4");   // pcm may be empty
//   s = render::render_pngs(*r, seq, 25, "/tmp/frames");             // frame_00000.png …
//
// Backend: OpenGL (an invisible GLFW window, render/gl_avatar.hpp) when a display and a GL 3.3
// context are available; otherwise the CPU synthesis (render/synth.hpp) seen by the same
// virtual frontal camera (render/avatar_camera.hpp), and one line on stderr says so. Both draw
// the same picture up to rasterisation details; backend() names the one in use.
//
// The look is the window's (render/avatar_window.hpp): the avatar face by default, the measured
// half face with OffscreenOptions::avatar_face = false.
// Pitfalls: the GL backend uses GLFW, so create and use the renderer on the main thread. The
// model and textures must outlive the renderer. Sequences are sampled at t = i/fps from their
// first timestamp (the last sample at or before t), for i = 0 … ⌊duration·fps⌋.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/face_model.hpp"
#include "render/avatar_camera.hpp"
#include "render/avatar_overlay.hpp"
#include "render/avatar_params.hpp"
#include "render/texture.hpp"
#include "render/video_writer.hpp"

namespace mother::render {

struct OffscreenOptions {
  AvatarCameraOptions camera;                  // picture size, field of view, mirror (selfie)
  int textures = 5;                            // 1 (neutral only) or 5 (blended)
  bool overlay = true;                         // the six parameter bars in the top-left corner
  Eigen::Vector3f background_bgr{48, 40, 36};  // BGR 0–255
  bool allow_gl = true;                        // false: always the CPU synthesis
  float light = 0.35f;  // shading under a light (GlAvatarOptions::light), 0..1, as the window;
                        // the OpenGL backend only: the CPU synthesis draws unlit (0)
  bool head = true;     // the skull, hair and neck behind the avatar face (render/head_shell.hpp),
                        // as the window; the OpenGL backend only
  bool avatar_face = true;  // the symmetric face, beads and make-up cleaned
                            // (render/avatar_face.hpp, framed from the midline), as the window
                            // shows it; false: the half face as measured, with its real textures
  bool check(std::string* why) const;
};

class OffscreenRenderer {
 public:
  static base::Status create(const model::FaceModel& model, const TextureSet& textures,
                             const OffscreenOptions& options,
                             std::unique_ptr<OffscreenRenderer>* out);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Renders posture `params`; `extra` is drawn over the picture (after the bars), may be null.
  base::Status render(const model::Params& params, cv::Mat* bgr, const Overlay* extra = nullptr);
  bool uses_gl() const;
  // "OpenGL (llvmpipe …, 4.5 (Core Profile) Mesa …)" or "CPU synthesis (…why…)".
  const std::string& backend() const;
  const OffscreenOptions& options() const;

 private:
  struct Impl;
  OffscreenRenderer();
  std::unique_ptr<Impl> impl_;
};

// Video of the sequence at `fps` (see VideoWriter for the codec), with `pcm` (mono, at
// `sample_rate` Hz) as its audio track when not empty.
base::Status render_video(OffscreenRenderer& renderer, const std::vector<ParamSample>& seq,
                          double fps, const std::vector<int16_t>& pcm, int sample_rate,
                          const std::string& path, const VideoOptions& video = {});
// PNG frames dir/frame_00000.png, … (the directory is created); *count gets the frame count.
base::Status render_pngs(OffscreenRenderer& renderer, const std::vector<ParamSample>& seq,
                         double fps, const std::string& dir, int* count = nullptr);

}  // namespace mother::render
