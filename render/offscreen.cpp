// render/offscreen.cpp — offscreen avatar rendering (OpenGL or CPU fallback), PNGs and video.
#include "render/offscreen.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>

#include "render/avatar_face.hpp"
#include "render/face_mesh.hpp"
#include "render/gl_avatar.hpp"
#include "render/gl_context.hpp"
#include "render/synth.hpp"

namespace mother::render {

using base::Status;

bool OffscreenOptions::check(std::string* why) const {
  if (!camera.check(why)) return false;
  if (!(light >= 0 && light <= 1)) {
    if (why) *why = "light must be in 0..1";
    return false;
  }
  if (textures != 1 && textures != 5) {
    if (why) *why = "textures must be 1 or 5";
    return false;
  }
  return true;
}

struct OffscreenRenderer::Impl {
  const model::FaceModel* model = nullptr;
  const TextureSet* textures = nullptr;
  OffscreenOptions opt;
  FaceMesh mesh;
  AvatarFace face;  // the avatar face's mesh and cleaned textures (when options.avatar_face)
  AvatarCamera camera;
  std::string backend;
  // GL backend (the renderer is declared after the context: destroyed first).
  std::unique_ptr<GlContext> gl;
  std::unique_ptr<GlAvatarRenderer> glr;
  // CPU backend.
  calib::Rig rig;
  std::unique_ptr<Synthesizer> synth;
  Synthesis out;
  Overlay overlay;
};

OffscreenRenderer::OffscreenRenderer() : impl_(std::make_unique<Impl>()) {}
OffscreenRenderer::~OffscreenRenderer() {
  if (impl_ && impl_->gl) {
    impl_->gl->make_current();
    impl_->glr.reset();
  }
}
bool OffscreenRenderer::uses_gl() const { return impl_->glr != nullptr; }
const std::string& OffscreenRenderer::backend() const { return impl_->backend; }
const OffscreenOptions& OffscreenRenderer::options() const { return impl_->opt; }

Status OffscreenRenderer::create(const model::FaceModel& model, const TextureSet& textures,
                                 const OffscreenOptions& options,
                                 std::unique_ptr<OffscreenRenderer>* out) {
  std::string why;
  if (!options.check(&why)) return Status::Error(EINVAL, "offscreen: " + why);
  if (textures.textures.empty())
    return Status::Error(Status::kBadInput, "offscreen: the texture set is empty");
  std::unique_ptr<OffscreenRenderer> r(new OffscreenRenderer());
  Impl& m = *r->impl_;
  m.model = &model;
  m.textures = &textures;
  m.opt = options;
  m.mesh = FaceMesh::from_model(model);
  AvatarCameraOptions cam = options.camera;
  if (options.avatar_face) {  // as the window (render/avatar_window.cpp)
    if (Status s = build_avatar_face(model, m.mesh, textures, {}, &m.face); !s.ok()) return s;
    m.mesh = m.face.mesh;
    m.textures = &m.face.textures;
    cam.symmetric = true;
  }
  m.camera = AvatarCamera::frontal(model, cam);
  std::string gl_why = "disabled";
  if (options.allow_gl) {
    GlContextOptions co;
    co.visible = false;
    co.width = options.camera.width;
    co.height = options.camera.height;
    co.title = "mother (offscreen)";
    Status s = GlContext::create(co, &m.gl);
    if (s.ok()) {
      GlAvatarOptions go;
      go.textures = options.textures;
      go.background_bgr = options.background_bgr;
      go.light = options.light;
      go.head = options.head && options.avatar_face;
      s = GlAvatarRenderer::create(model, m.mesh, *m.textures, m.camera, go, &m.glr);
      if (s.ok()) m.backend = "OpenGL (" + m.gl->renderer() + ", " + m.gl->version() + ")";
    }
    if (!s.ok()) {
      m.glr.reset();
      m.gl.reset();
      gl_why = s.message;
    }
  }
  if (!m.glr) {
    m.rig = m.camera.rig();
    SynthOptions so;
    so.textures = options.textures;
    so.images = true;
    so.other_view = true;  // as the OpenGL renderer draws the avatar
    m.synth = std::make_unique<Synthesizer>(model, m.mesh, *m.textures, m.rig, so);
    m.backend = "CPU synthesis (no OpenGL: " + gl_why + ")";
    static std::once_flag once;
    std::call_once(once, [&] {
      std::cerr << "mother: rendering offscreen with the CPU synthesis (no OpenGL: " << gl_why
                << ")\n";
    });
  }
  *out = std::move(r);
  return Status::Ok();
}

Status OffscreenRenderer::render(const model::Params& params, cv::Mat* bgr, const Overlay* extra) {
  Impl& m = *impl_;
  m.overlay.clear();
  if (m.opt.overlay) add_parameter_bars(params, 8, 8, m.camera.width >= 480 ? 2 : 1, &m.overlay);
  if (extra) {
    m.overlay.rects.insert(m.overlay.rects.end(), extra->rects.begin(), extra->rects.end());
    m.overlay.lines.insert(m.overlay.lines.end(), extra->lines.begin(), extra->lines.end());
  }
  if (m.glr) {
    m.gl->make_current();
    m.glr->draw(params, &m.overlay);
    m.glr->read(bgr);
    return Status::Ok();
  }
  m.synth->run(params, m.camera.camera_from_head, &m.out);
  const ViewSynthesis& v = m.out.view[kDirect];
  const Eigen::Vector3f& b = m.opt.background_bgr;
  bgr->create(m.camera.height, m.camera.width, CV_8UC3);
  bgr->setTo(cv::Scalar(b[0], b[1], b[2]));
  if (!v.bgr.empty()) v.bgr.copyTo(*bgr, v.mask);
  if (m.camera.mirror) cv::flip(*bgr, *bgr, 1);
  draw_overlay(m.overlay, bgr);
  return Status::Ok();
}

namespace {

int frame_count(const std::vector<ParamSample>& seq, double fps) {
  return int(std::floor(double(sequence_duration_us(seq)) * 1e-6 * fps + 1e-9)) + 1;
}

}  // namespace

Status render_video(OffscreenRenderer& renderer, const std::vector<ParamSample>& seq, double fps,
                    const std::vector<int16_t>& pcm, int sample_rate, const std::string& path,
                    const VideoOptions& video) {
  if (seq.empty()) return Status::Error(EINVAL, path + ": no parameters to render");
  VideoOptions vo = video;
  vo.fps = fps;
  vo.audio_sample_rate = pcm.empty() ? 0 : sample_rate;
  const AvatarCameraOptions& c = renderer.options().camera;
  VideoWriter w;
  Status s = w.open(path, c.width, c.height, vo);
  if (!s.ok()) return s;
  if (!pcm.empty() && !(s = w.write_audio(pcm.data(), pcm.size())).ok()) return s;
  cv::Mat img;
  const int n = frame_count(seq, fps);
  for (int i = 0; i < n; ++i) {
    const int64_t t = int64_t(std::llround(double(i) * 1e6 / fps));
    if (!(s = renderer.render(seq[sample_index(seq, t)].params, &img)).ok()) return s;
    if (!(s = w.write(img)).ok()) return s;
  }
  return w.close();
}

Status render_pngs(OffscreenRenderer& renderer, const std::vector<ParamSample>& seq, double fps,
                   const std::string& dir, int* count) {
  if (seq.empty()) return Status::Error(EINVAL, dir + ": no parameters to render");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::Error(EIO, dir + ": " + ec.message());
  cv::Mat img;
  const int n = frame_count(seq, fps);
  for (int i = 0; i < n; ++i) {
    const int64_t t = int64_t(std::llround(double(i) * 1e6 / fps));
    Status s = renderer.render(seq[sample_index(seq, t)].params, &img);
    if (!s.ok()) return s;
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%05d.png", i);
    if (!cv::imwrite(dir + name, img)) return Status::Error(EIO, dir + name + ": cannot write");
  }
  if (count) *count = n;
  return Status::Ok();
}

}  // namespace mother::render
