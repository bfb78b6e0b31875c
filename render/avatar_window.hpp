// render/avatar_window.hpp — the avatar window (`mother view`, `mother track --view`): the
// textured talking head seen from a virtual camera in front of the face (by default the
// symmetric avatar face of render/avatar_face.hpp, seen from the midline), mirrored by default
// (selfie view), an overlay with the six parameters as bars and the fps, playing a parameter
// sequence at its timestamps or driven live through an AvatarFeed (then the camera frame is
// shown beside the avatar, with the tracker's fitted points drawn over it).
//
//   render::AvatarWindowOptions o;                   // 640×480 avatar, mirrored, 5 textures
//   render::AvatarWindowStats st;
//   // play a CSV:
//   base::Status s = render::run_avatar_window(model, textures, o, &seq, nullptr, &st);
//   // or live (the tracker runs in another thread and pushes into `feed`):
//   s = render::run_avatar_window(model, textures, o, nullptr, &feed, &st);
//
// Keys: space pause/resume, m mirror on/off, s screenshot (options.screenshot, or
// mother-view-NNN.png in the working directory), q or Esc quit. Closing the window quits.
// With frames > 0 the window renders that many frames as fast as it can (no vsync), writes
// options.screenshot of the last one and returns: st.fps is then the renderer's throughput.
// Otherwise the window draws at most at the display rate (60 Hz when GLFW reports none, as under
// Xvfb) and, live, only when the feed has a new result, a key was pressed or once a second: a
// window without vsync would otherwise redraw as fast as software GL allows and take the
// tracker's CPU.
// Live, the camera panel shows the update's frame letterboxed at the right, its overlay_px /
// overlay_edges drawn over it (render/avatar_mesh_overlay.hpp makes the fitted mesh's) and a
// status line (tracker fps, sequence, RMS, status).
//
// Pitfalls: call from the main thread (GLFW). A live feed that is closed keeps the window on the
// last state until the user quits (or `quit_when_feed_closes`). Exit codes: the Status says
// ENODEV when there is no display (the message suggests xvfb-run).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "model/face_model.hpp"
#include "render/avatar_camera.hpp"
#include "render/avatar_feed.hpp"
#include "render/avatar_params.hpp"
#include "render/texture.hpp"

namespace mother::render {

struct AvatarWindowOptions {
  AvatarCameraOptions camera;                  // avatar picture size, field of view, mirror
  int textures = 5;                            // 1 (neutral only) or 5 (blended)
  bool overlay = true;                         // parameter bars and fps
  bool avatar_face = true;                     // the symmetric face, beads and make-up cleaned
                                               // (render/avatar_face.hpp); false: the measured
                                               // half face with its real textures
  bool loop = true;                            // replay the sequence when it ends
  int frames = 0;                              // > 0: quit after this many frames (benchmark,
                                               // screenshot); 0: run until the user quits
  std::string screenshot;                      // PNG written on exit when frames > 0, and by 's'
  bool visible = true;                         // false: an invisible window (tests)
  bool quit_when_feed_closes = false;          // live: quit when the producer closes the feed
                                               // (after drawing its last update)
  bool screenshot_on_exit = false;             // write options.screenshot of the last frame
                                               // however the loop ends (q, window closed, feed
                                               // closed), not only after `frames`
  int panel_width = 0;                         // live camera panel, pixels; 0: 4/3 of the height
  Eigen::Vector3f background_bgr{48, 40, 36};  // BGR 0–255
  float light = 0.35f;  // shading under a light above the camera (GlAvatarOptions::light), 0..1;
                        // 0: unlit, the captured textures' own shading only
  bool head = true;     // the generic skull, hair and neck behind the avatar face
                        // (render/head_shell.hpp; not with the measured half face)
  std::string title = "mother view";
  bool check(std::string* why) const;
};

struct AvatarWindowStats {
  int frames = 0;                        // frames rendered
  double seconds = 0;                    // wall time of the loop
  double fps = 0;                        // frames / seconds
  std::string backend;                   // GL_RENDERER and version
  std::vector<std::string> screenshots;  // files written
  uint64_t updates = 0;                  // live updates taken from the feed
};

base::Status run_avatar_window(const model::FaceModel& model, const TextureSet& textures,
                               const AvatarWindowOptions& options,
                               const std::vector<ParamSample>* sequence, AvatarFeed* feed,
                               AvatarWindowStats* stats);

}  // namespace mother::render
