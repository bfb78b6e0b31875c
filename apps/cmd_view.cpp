// `mother view --model model.yaml [--params FILE.csv] [--mirror|--no-mirror]
//  [--screenshot OUT.png --frames N] [--video OUT.mp4] [--pngs DIR] [--no-overlay] [--measured]
//  [--light L] [--no-head]`:
// the avatar window — the textured talking head (render/avatar_window.hpp: the symmetric face
// with cleaned textures; --measured: the measured half face with its beads and make-up) playing
// a parameter CSV (the tracker's or `mother say`'s columns) at its timestamps, or the neutral
// posture without --params. Keys: space pause, m mirror, s screenshot, q/Esc quit. --frames N
// renders N frames as fast as possible and prints the frame rate; with --screenshot it saves the
// last one. --video and --pngs render the whole sequence offscreen at --fps (OpenGL, or the CPU
// synthesis when there is no display), with the same look (--measured too). The model's textures
// (<model>.textures/, `mother textures`) are required.
#if HAVE_MOTHER_RENDER
#include <cstdio>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "apps/command.hpp"
#include "model/face_model.hpp"
#include "render/avatar_params.hpp"
#include "render/avatar_window.hpp"
#include "render/gl_context.hpp"
#include "render/offscreen.hpp"
#include "render/texture.hpp"

namespace mother::apps {
namespace {

struct ViewOptions {
  std::string model, params, screenshot, video, pngs;
  bool mirror = true;
  int frames = 0;
  double fps = 25;
  render::AvatarWindowOptions window;
};

// The offscreen renderer draws what the window would: same camera, textures, overlay, background.
render::OffscreenOptions offscreen_options(const render::AvatarWindowOptions& w) {
  render::OffscreenOptions oo;
  oo.camera = w.camera;
  oo.textures = w.textures;
  oo.overlay = w.overlay;
  oo.background_bgr = w.background_bgr;
  oo.avatar_face = w.avatar_face;
  oo.light = w.light;
  oo.head = w.head;
  return oo;
}

int run_view(const ViewOptions& o) {
  model::FaceModel model;
  base::Status s = model::FaceModel::load(o.model, &model);
  if (!s.ok()) return fail(s.exit_code(), "view", s.message);
  render::TextureSet textures;
  s = render::TextureSet::load(o.model, &textures);
  if (!s.ok() || textures.textures.empty())
    return fail(2, "view",
                o.model + " has no textures (" + (s.ok() ? "empty set" : s.message) +
                    "): capture them first with `mother textures`");
  std::vector<render::ParamSample> seq;
  if (!o.params.empty()) {
    s = render::load_param_csv(o.params, &seq);
    if (!s.ok()) return fail(2, "view", s.message);
  } else {
    seq.push_back({});  // the neutral posture
  }
  render::AvatarWindowOptions w = o.window;
  w.camera.mirror = o.mirror;
  w.frames = o.frames;
  w.screenshot = o.screenshot;
  std::string why;
  if (!w.check(&why)) return fail(2, "view", why);
  if (o.fps <= 0 || o.fps > 240) return fail(2, "view", "--fps must be in (0, 240]");

  if (!o.video.empty() || !o.pngs.empty()) {
    std::unique_ptr<render::OffscreenRenderer> r;
    s = render::OffscreenRenderer::create(model, textures, offscreen_options(w), &r);
    if (!s.ok()) return fail(s.exit_code(), "view", s.message);
    if (r->uses_gl()) std::cerr << "view: rendering with " << r->backend() << "\n";
    if (!o.video.empty()) {
      s = render::render_video(*r, seq, o.fps, {}, 0, o.video);
      if (!s.ok()) return fail(s.exit_code(), "view", s.message);
      std::cout << "wrote " << o.video << "\n";
    }
    if (!o.pngs.empty()) {
      int n = 0;
      s = render::render_pngs(*r, seq, o.fps, o.pngs, &n);
      if (!s.ok()) return fail(s.exit_code(), "view", s.message);
      std::cout << "wrote " << n << " frames to " << o.pngs << "\n";
    }
    if (o.screenshot.empty()) return 0;
  }

  std::string no_display;
  if (!render::display_available(&no_display)) {
    if (o.screenshot.empty()) return fail(2, "view", no_display);
    // A screenshot needs no window: render it offscreen (CPU synthesis).
    std::unique_ptr<render::OffscreenRenderer> r;
    s = render::OffscreenRenderer::create(model, textures, offscreen_options(w), &r);
    if (!s.ok()) return fail(s.exit_code(), "view", s.message);
    cv::Mat img;
    const int64_t t = int64_t((o.frames > 1 ? o.frames - 1 : 0) * 1e6 / o.fps);
    s = r->render(seq[render::sample_index(seq, t)].params, &img);
    if (!s.ok()) return fail(s.exit_code(), "view", s.message);
    if (!cv::imwrite(o.screenshot, img)) return fail(1, "view", o.screenshot + ": cannot write");
    std::cout << "wrote " << o.screenshot << " (" << r->backend() << ")\n";
    return 0;
  }
  render::AvatarWindowStats st;
  s = render::run_avatar_window(model, textures, w, &seq, nullptr, &st);
  if (!s.ok()) {
    const bool display = s.code == ENODEV || s.code == base::Status::kUnsupported;
    return fail(display ? 2 : s.exit_code(), "view",
                s.message + (display ? " (try `xvfb-run -a mother view ...`)" : ""));
  }
  std::printf("renderer: %s\n", st.backend.c_str());
  std::printf("frames: %d in %.3f s: %.1f fps\n", st.frames, st.seconds, st.fps);
  for (const std::string& f : st.screenshots) std::printf("wrote %s\n", f.c_str());
  return 0;
}

void setup(CLI::App& root, Runner* run) {
  auto* c = root.add_subcommand("view", "Show the textured talking head (avatar window)");
  auto o = std::make_shared<ViewOptions>();
  c->add_option("--model", o->model, "model.yaml (mother build-model) with its textures")
      ->required();
  c->add_option("--params", o->params,
                "Parameter CSV (mother track --out, mother say --params); default: neutral");
  c->add_flag("--mirror,!--no-mirror", o->mirror, "Selfie view, flipped left-right (default)");
  c->add_option("--screenshot", o->screenshot, "PNG of the last frame (with --frames)");
  c->add_option("--frames", o->frames, "Render N frames as fast as possible, then quit");
  c->add_option("--video", o->video, "Render the sequence offscreen to a video (.mp4)");
  c->add_option("--pngs", o->pngs, "Render the sequence offscreen to DIR/frame_NNNNN.png");
  c->add_option("--fps", o->fps, "Frame rate of --video/--pngs");
  c->add_option("--textures", o->window.textures, "Blended textures: 1 or 5");
  c->add_option("--width", o->window.camera.width, "Avatar picture width, pixels (even)");
  c->add_option("--height", o->window.camera.height, "Avatar picture height, pixels (even)");
  c->add_option("--yaw", o->window.camera.yaw_deg,
                "Turn the virtual camera toward the speaker's left, degrees");
  c->add_option("--fov", o->window.camera.fov_deg, "Vertical field of view, degrees");
  c->add_flag("!--no-overlay", o->window.overlay, "Hide the parameter bars and fps");
  c->add_option("--light", o->window.light,
                "Shading under a light above the camera, 0 (unlit: the textures' own shading) "
                "to 1 (default 0.35; OpenGL only)");
  c->add_flag("!--no-head", o->window.head,
              "The face alone, without the generic skull, hair and neck behind it");
  c->add_flag("!--measured", o->window.avatar_face,
              "Show the measured half face with its real textures (beads, make-up) instead of "
              "the symmetric, cleaned avatar face");
  c->add_flag("!--no-loop", o->window.loop, "Stop on the last posture instead of replaying");
  *run = [o] { return run_view(*o); };
}
MOTHER_COMMAND(75, setup);

}  // namespace
}  // namespace mother::apps
#endif  // HAVE_MOTHER_RENDER
