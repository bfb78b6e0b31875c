// render/avatar_window.cpp — the interactive avatar window (GLFW event loop around GlAvatar).
#include "render/avatar_window.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "render/avatar_face.hpp"
#include "render/face_mesh.hpp"
#include "render/gl_avatar.hpp"
#include "render/gl_context.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace mother::render {

using base::Status;

bool AvatarWindowOptions::check(std::string* why) const {
  if (!camera.check(why)) return false;
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (textures != 1 && textures != 5) return bad("textures must be 1 or 5");
  if (frames < 0) return bad("frames must be >= 0");
  if (panel_width < 0 || panel_width > 4096) return bad("panel_width must be in 0..4096");
  if (!(light >= 0 && light <= 1)) return bad("light must be in 0..1");
  return true;
}

namespace {

struct Keys {
  bool pause = false, mirror_toggle = false, shot = false, quit = false;
  bool redraw = false;  // a key, an expose or a resize: the next tick draws even without news
};

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  Keys* k = static_cast<Keys*>(glfwGetWindowUserPointer(w));
  k->redraw = true;
  switch (key) {
    case GLFW_KEY_SPACE:
      k->pause = !k->pause;
      break;
    case GLFW_KEY_M:
      k->mirror_toggle = true;
      break;
    case GLFW_KEY_S:
      k->shot = true;
      break;
    case GLFW_KEY_Q:
    case GLFW_KEY_ESCAPE:
      k->quit = true;
      break;
    default:
      break;
  }
}

void on_damage(GLFWwindow* w) { static_cast<Keys*>(glfwGetWindowUserPointer(w))->redraw = true; }
void on_resize(GLFWwindow* w, int, int) { on_damage(w); }

// The display's refresh period, s: the primary monitor's rate, else 60 Hz (Xvfb may say 0).
double display_period_s() {
  GLFWmonitor* mon = glfwGetPrimaryMonitor();
  const GLFWvidmode* mode = mon ? glfwGetVideoMode(mon) : nullptr;
  const int hz = mode ? mode->refreshRate : 0;
  return 1.0 / (hz >= 24 && hz <= 240 ? hz : 60);
}

std::string next_screenshot_name(const std::string& base, int n) {
  if (!base.empty()) {
    if (n == 0) return base;
    const std::filesystem::path p(base);
    char suffix[16];
    std::snprintf(suffix, sizeof suffix, "-%03d", n);
    return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
  }
  char name[32];
  std::snprintf(name, sizeof name, "mother-view-%03d.png", n);
  return name;
}

Status write_shot(const GlAvatarRenderer& r, const std::string& name, cv::Mat* img,
                  AvatarWindowStats* st) {
  r.read(img);
  if (!cv::imwrite(name, *img)) return Status::Error(EIO, name + ": cannot write the screenshot");
  st->screenshots.push_back(name);
  return Status::Ok();
}

}  // namespace

Status run_avatar_window(const model::FaceModel& model, const TextureSet& textures,
                         const AvatarWindowOptions& o, const std::vector<ParamSample>* seq,
                         AvatarFeed* feed, AvatarWindowStats* stats) {
  std::string why;
  if (!o.check(&why)) return Status::Error(EINVAL, "view: " + why);
  if (textures.textures.empty())
    return Status::Error(Status::kBadInput, "view: the model has no textures");
  if (seq && seq->empty()) return Status::Error(EINVAL, "view: the parameter sequence is empty");
  AvatarWindowStats st;
  const FaceMesh half = FaceMesh::from_model(model);
  // The avatar's look: the symmetric face with cleaned textures (render/avatar_face.hpp), seen
  // from the midline; or the measured half face with the real textures.
  AvatarFace face;
  AvatarCameraOptions co_cam = o.camera;
  if (o.avatar_face) {
    Status fs = build_avatar_face(model, half, textures, {}, &face);
    if (!fs.ok()) return fs;
    co_cam.symmetric = true;
  }
  const FaceMesh& mesh = o.avatar_face ? face.mesh : half;
  const TextureSet& tex = o.avatar_face ? face.textures : textures;
  const AvatarCamera camera = AvatarCamera::frontal(model, co_cam);
  GlAvatarOptions go;
  go.textures = o.textures;
  go.background_bgr = o.background_bgr;
  go.light = o.light;
  go.head = o.head && o.avatar_face;
  if (feed) go.panel_width = o.panel_width > 0 ? o.panel_width : (o.camera.height * 4 / 3) & ~1;
  GlContextOptions co;
  co.visible = o.visible;
  co.width = o.camera.width + go.panel_width;
  co.height = o.camera.height;
  co.title = o.title;
  co.vsync = o.frames == 0;  // a counted run measures the renderer, not the display
  std::unique_ptr<GlContext> gl;
  Status s = GlContext::create(co, &gl);
  if (!s.ok()) return s;
  std::unique_ptr<GlAvatarRenderer> r;
  s = GlAvatarRenderer::create(model, mesh, tex, camera, go, &r);
  if (!s.ok()) return s;
  st.backend = gl->renderer() + ", " + gl->version();
  Keys keys;
  glfwSetWindowUserPointer(gl->window(), &keys);
  glfwSetKeyCallback(gl->window(), on_key);
  glfwSetWindowRefreshCallback(gl->window(), on_damage);
  glfwSetFramebufferSizeCallback(gl->window(), on_resize);

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto last = start, first_done = start, last_draw = start;
  double play_s = 0;  // playback position, seconds (frozen while paused)
  double fps = 0;     // exponential average of the drawing rate
  // Pacing (interactive runs; a counted run draws as fast as it can): one pass per display
  // tick at most — where vsync takes no effect (Xvfb, llvmpipe) the loop would otherwise draw
  // as fast as the renderer goes and take CPU from the tracker — and, live, a draw only when
  // the feed has news (or a key, an expose, a resize; once a second for the overlay). Ticks are
  // 0.95 of the display period after the previous pass began: with vsync the swap already
  // paces passes at the period, so the wait adds nothing to it.
  const bool paced = o.frames == 0;
  const double period_s = display_period_s();
  auto next_pass = start;
  int shots = 0;
  AvatarUpdate live;
  bool have_live = false;
  model::Params params = model::Params::Zero();
  Overlay ov;
  cv::Mat shot_img;
  bool shot_pending = false;  // screenshot_on_exit and the last frame drawn is not saved yet
  const int scale = o.camera.width >= 480 ? 2 : 1;
  for (;;) {
    glfwPollEvents();
    while (paced && !keys.quit && !glfwWindowShouldClose(gl->window())) {
      const double left = std::chrono::duration<double>(next_pass - Clock::now()).count();
      if (left <= 0) break;
      glfwWaitEventsTimeout(left);  // returns early on events; keys are handled at the tick
    }
    if (keys.quit || glfwWindowShouldClose(gl->window())) break;
    const auto now = Clock::now();
    next_pass = now + std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>(0.95 * period_s));
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    if (keys.mirror_toggle) {
      r->set_mirror(!r->mirror());
      keys.mirror_toggle = false;
    }
    if (!keys.pause) play_s += dt;

    bool feed_ended = false;  // the producer closed the feed and its last update is drawn now
    bool news = false;        // an update was taken on this pass
    if (feed) {
      const bool closed = feed->closed();  // before take: an update pushed before close is taken
      if (!keys.pause && feed->take(&live)) {
        have_live = true;
        news = true;
        ++st.updates;
        r->set_panel_image(live.camera_bgr);
      }
      if (have_live) params = live.params;
      feed_ended = o.quit_when_feed_closes && closed && !feed->pending();
    } else if (seq) {
      const double dur = double(sequence_duration_us(*seq)) * 1e-6;
      double t = play_s;
      if (o.loop && dur > 0 && t > dur) t = std::fmod(t, dur);
      params = (*seq)[sample_index(*seq, int64_t(std::llround(t * 1e6)))].params;
    }

    if (paced && feed && !news && !keys.redraw && !feed_ended && st.frames > 0 &&
        std::chrono::duration<double>(now - last_draw).count() < 1.0)
      continue;  // nothing new to show: the window keeps its last picture
    keys.redraw = false;
    const double since_draw = std::chrono::duration<double>(now - last_draw).count();
    last_draw = now;
    if (st.frames > 0 && since_draw > 0)
      fps = fps == 0 ? 1 / since_draw : 0.9 * fps + 0.1 / since_draw;

    ov.clear();
    if (o.overlay) {
      add_parameter_bars(params, 8, 8, scale, &ov);
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f FPS%s", fps, keys.pause ? " PAUSED" : "");
      const float x = float(o.camera.width - 8 - text_width(buf, scale));
      ov.rects.push_back({x - 3.f * scale,
                          5.f * scale,
                          float(text_width(buf, scale) + 6 * scale),
                          float(text_height(scale) + 6 * scale),
                          {0, 0, 0, 0.55f}});
      add_text(buf, x, 8.f * scale, scale, {1, 1, 0.4f, 1}, &ov);
      if (!r->mirror())
        add_text("NOT MIRRORED", 8, float(o.camera.height - 8 - text_height(scale)), scale,
                 {1, 0.6f, 0.3f, 1}, &ov);
      if (feed && have_live) {
        int n = std::snprintf(buf, sizeof buf, "TRACKER %.1f FPS  #%llu", live.fps,
                              static_cast<unsigned long long>(live.sequence));
        if (live.rms >= 0 && n > 0 && n < int(sizeof buf))
          n += std::snprintf(buf + n, sizeof buf - size_t(n), "  RMS %.1f", live.rms);
        if (!live.status.empty() && n > 0 && n < int(sizeof buf))
          std::snprintf(buf + n, sizeof buf - size_t(n), "  %s", live.status.c_str());
        const bool lost = live.status == "lost";
        add_text(buf, float(o.camera.width + 8), 8, scale,
                 lost ? Eigen::Vector4f(1, 0.35f, 0.3f, 1) : Eigen::Vector4f(0.4f, 1, 0.4f, 1),
                 &ov);
      } else if (feed) {
        add_text("WAITING FOR THE TRACKER", float(o.camera.width + 8), 8, scale, {1, 1, 1, 1}, &ov);
      }
    }
    if (feed && have_live && !live.camera_bgr.empty()) {
      const Eigen::Vector4f pt(0.2f, 1, 0.3f, 1), edge(0.2f, 0.9f, 1, 0.8f);
      const size_t npx = live.overlay_px.size();
      for (const auto& e : live.overlay_edges) {
        if (e[0] < 0 || e[1] < 0 || size_t(e[0]) >= npx || size_t(e[1]) >= npx) continue;
        const Eigen::Vector2f& a = live.overlay_px[size_t(e[0])];
        const Eigen::Vector2f& b = live.overlay_px[size_t(e[1])];
        if (!a.allFinite() || !b.allFinite()) continue;
        ov.lines.push_back({r->panel_pixel(a), r->panel_pixel(b), edge});
      }
      const size_t dots = live.overlay_dots < 0 ? npx : std::min(npx, size_t(live.overlay_dots));
      for (size_t i = 0; i < dots; ++i) {
        if (!live.overlay_px[i].allFinite()) continue;
        const Eigen::Vector2f q = r->panel_pixel(live.overlay_px[i]);
        ov.rects.push_back({q.x() - 1, q.y() - 1, 3, 3, pt});
      }
    }
    r->draw(params, &ov);
    ++st.frames;
    if (st.frames == 1) {
      glFinish();
      first_done = Clock::now();
    }
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(gl->window(), &fw, &fh);
    if (fw > 0 && fh > 0) r->present(fw, fh);
    glfwSwapBuffers(gl->window());

    const bool final_frame = (o.frames > 0 && st.frames >= o.frames) || feed_ended;
    shot_pending = o.screenshot_on_exit && !o.screenshot.empty();
    if (keys.shot || (final_frame && !o.screenshot.empty())) {
      keys.shot = false;
      s = write_shot(*r, next_screenshot_name(o.screenshot, shots++), &shot_img, &st);
      if (!s.ok()) return s;
      shot_pending = false;
    }
    if (final_frame) break;
  }
  // Quit by key or by closing the window: the framebuffer still holds the last frame drawn.
  if (shot_pending && st.frames > 0) {
    s = write_shot(*r, next_screenshot_name(o.screenshot, shots++), &shot_img, &st);
    if (!s.ok()) return s;
  }
  const auto end = Clock::now();
  st.seconds = std::chrono::duration<double>(end - start).count();
  // The rate excludes the first frame: shader compilation and first uploads happen there.
  const double steady = std::chrono::duration<double>(end - first_done).count();
  st.fps = st.frames > 1 && steady > 0 ? (st.frames - 1) / steady : 0;
  r.reset();  // GL objects go while the context is current
  if (stats) *stats = st;
  return Status::Ok();
}

}  // namespace mother::render
