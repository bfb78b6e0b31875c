// tests/render/avatar_util.hpp — shared by the avatar face's tests (avatar_face_test.cpp,
// avatar_border_test.cpp): the corpus fixture's captured textures and avatar face (built once
// per process), a painter that draws a (mesh, textures) pair with OpenGL under a display or
// else with the CPU synthesis, the key colour round the face, and the test postures.
// MOTHER_KEEP_TEST_FILES=1 keeps the pictures in /tmp/mother_avatar_face/.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "render/avatar_camera.hpp"
#include "render/avatar_face.hpp"
#include "render/avatar_outline.hpp"
#include "render/blend.hpp"
#include "render/gl_avatar.hpp"
#include "render/gl_context.hpp"
#include "render/synth.hpp"
#include "tests/render/render_util.hpp"

namespace mother::render::avatar_testing {

using testing::corpus;

inline const Eigen::Vector3f kKey(255, 0, 255);  // background no face pixel has

// Captured textures of the corpus fixture (5 farthest postures, true poses), and the avatar
// face built from them — once per process.
struct Fixture {
  TextureSet textures;
  AvatarFace face, uncleaned;
};
inline const Fixture& fixture() {
  static Fixture* f = [] {
    auto* f = new Fixture;
    const auto& c = corpus();
    std::vector<CaptureFrame> frames;
    for (int p : pick_extremes(c.model, 5)) frames.push_back(c.capture_frame(p));
    if (!capture_textures(c.model, c.mesh, c.truth.rig, frames, &f->textures).ok()) std::abort();
    fit_blending(c.model, c.mesh, &f->textures);
    if (!build_avatar_face(c.model, c.mesh, f->textures, {}, &f->face).ok()) std::abort();
    AvatarFaceOptions raw;
    raw.clean = false;
    if (!build_avatar_face(c.model, c.mesh, f->textures, raw, &f->uncleaned).ok()) std::abort();
    return f;
  }();
  return *f;
}

inline std::string keep_dir() {
  if (!std::getenv("MOTHER_KEEP_TEST_FILES")) return "";
  const std::string d = "/tmp/mother_avatar_face";
  std::filesystem::create_directories(d);
  return d;
}

// The avatar picture of (mesh, textures): OpenGL when there is a display, else the CPU
// synthesis seen by the same camera (as render/offscreen.cpp composes it).
class Painter {
 public:
  Painter(const FaceMesh& mesh, const TextureSet& tex, bool symmetric, bool mirror) {
    const auto& c = corpus();
    AvatarCameraOptions co;
    co.symmetric = symmetric;
    co.mirror = mirror;
    camera_ = AvatarCamera::frontal(c.model, co);
    std::string why;
    if (display_available(&why)) {
      GlContextOptions go;
      go.visible = false;
      if (GlContext::create(go, &gl_).ok()) {
        GlAvatarOptions ao;
        ao.background_bgr = kKey;
        if (!GlAvatarRenderer::create(c.model, mesh, tex, camera_, ao, &glr_).ok()) glr_.reset();
      }
    }
    if (!glr_) {
      rig_ = camera_.rig();
      SynthOptions so;
      so.other_view = true;  // as OpenGL draws the avatar
      synth_ = std::make_unique<Synthesizer>(c.model, mesh, tex, rig_, so);
    }
  }
  ~Painter() {
    if (gl_) gl_->make_current();
    glr_.reset();
  }
  bool gl() const { return glr_ != nullptr; }
  cv::Mat draw(const model::Params& p) {
    cv::Mat img;
    if (glr_) {
      gl_->make_current();
      glr_->draw(p, nullptr);
      glr_->read(&img);
      return img;
    }
    synth_->run(p, camera_.camera_from_head, &out_);
    img.create(camera_.height, camera_.width, CV_8UC3);
    img.setTo(cv::Scalar(kKey[0], kKey[1], kKey[2]));
    out_.view[kDirect].bgr.copyTo(img, out_.view[kDirect].mask);
    if (camera_.mirror) cv::flip(img, img, 1);
    return img;
  }

 private:
  AvatarCamera camera_;
  std::unique_ptr<GlContext> gl_;
  std::unique_ptr<GlAvatarRenderer> glr_;
  calib::Rig rig_;
  std::unique_ptr<Synthesizer> synth_;
  Synthesis out_;
};

inline cv::Mat face_mask(const cv::Mat& bgr) {
  cv::Mat key;
  cv::inRange(bgr, cv::Scalar(kKey[0], kKey[1], kKey[2]), cv::Scalar(kKey[0], kKey[1], kKey[2]),
              key);
  return key == 0;
}

// Postures: neutral, [a] (jaw open), [u] (rounded, protruded), [i] (spread), closed [p], and
// the five texture postures.
inline std::vector<std::pair<std::string, model::Params>> postures() {
  std::vector<std::pair<std::string, model::Params>> out;
  model::Params p = model::Params::Zero();
  out.push_back({"neutral", p});
  p[model::kJawOpening] = 2.5;
  p[model::kLipClosing] = -0.8;
  out.push_back({"a", p});
  p = model::Params::Zero();
  p[model::kLipProtrusion] = 2.5;
  p[model::kJawOpening] = 0.5;
  out.push_back({"u", p});
  p = model::Params::Zero();
  p[model::kLipProtrusion] = -2;
  p[model::kLipRaising] = 1;
  out.push_back({"i", p});
  p = model::Params::Zero();
  p[model::kLipClosing] = 2.5;
  out.push_back({"p", p});
  for (const Texture& t : fixture().textures.textures)
    out.push_back({"tex_" + t.posture, t.params});
  return out;
}

// The final outline seen from the front: fill_outline_pockets finds no notch to fill (nor one
// it would leave for being too deep or folded).
inline BorderFill notches_left(const FaceMesh& mesh) {
  const int W = mesh.vertex_count();
  std::vector<Eigen::Vector2d> yz(static_cast<size_t>(W));
  std::vector<uint8_t> lip(size_t(W), 0);
  for (int i = 0; i < W; ++i) yz[size_t(i)] = mesh.vertex_mean.segment<2>(3 * i + 1).cast<double>();
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    if (mesh.triangle_group[t] == 0)
      for (int i : mesh.triangles[t]) lip[size_t(i)] = 1;
  return fill_outline_pockets(yz, mesh.triangles, lip, {});
}

}  // namespace mother::render::avatar_testing
