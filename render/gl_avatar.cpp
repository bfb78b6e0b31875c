// render/gl_avatar.cpp — OpenGL 3.3 core renderer of the textured talking head.
#include "render/gl_avatar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>

#include "render/blend.hpp"
#include "render/gl_avatar_shaders.hpp"
#include "render/gl_context.hpp"
#include "render/head_shell.hpp"
#include "render/parts.hpp"

namespace mother::render {

using base::Status;

namespace {

constexpr int kMaxTextures = 5;

struct Vertex2d {
  float x, y, r, g, b, a, u, v;
};

}  // namespace

bool GlAvatarOptions::check(std::string* why) const {
  if (textures < 1 || textures > kMaxTextures) {
    if (why) *why = "textures must be in 1..5";
    return false;
  }
  if (panel_width < 0 || panel_width > 4096 || panel_width % 2) {
    if (why) *why = "panel_width must be even, in 0..4096";
    return false;
  }
  if (!(light >= 0 && light <= 1)) {
    if (why) *why = "light must be in 0..1";
    return false;
  }
  if (!light_in_head.allFinite() || !(light_in_head.normalized().x() > 0.1f)) {
    if (why) *why = "light_in_head must be finite and in front of the face (x > 0)";
    return false;
  }
  return true;
}

struct GlAvatarRenderer::Impl {
  const model::FaceModel& model;
  const FaceMesh& mesh;
  const TextureSet& tex;
  AvatarCamera camera;
  GlAvatarOptions opt;
  MouthParts parts;
  int ntex = 0, W = 0, H = 0;
  std::vector<Eigen::Vector3f> v;   // mesh vertices (head frame)
  std::vector<float> face_pos;      // 9 floats per triangle
  std::vector<float> face_nrm;      // 9 floats per triangle: the vertex normals (head frame)
  std::vector<Eigen::Vector3f> vn;  // vertex normals (head frame)
  std::vector<float> part_pos;      // 9 floats per part triangle
  std::vector<float> alpha;
  std::vector<Vertex2d> v2d;
  int part_triangles = 0;
  int shell_triangles = 0;  // the head shell's, after the parts' in the parts' buffers
  cv::Size panel_image;     // size of the panel image (for panel_pixel)
  GlProgram face_prog, flat_prog, prog2d;
  GlVertexArray face_vao, part_vao, vao2d;
  GlBuffer face_pos_buf, face_nrm_buf, face_attr_buf, part_pos_buf, part_col_buf, buf2d;
  GlTexture atlas[kMaxTextures];
  GlTexture panel_tex;
  GlFramebuffer fbo;
  GlRenderbuffer colour_rb, depth_rb;

  Impl(const model::FaceModel& m, const FaceMesh& fm, const TextureSet& t, const AvatarCamera& c,
       const GlAvatarOptions& o)
      : model(m), mesh(fm), tex(t), camera(c), opt(o), parts(MouthParts::build(m, fm)) {}

  Status build() {
    std::string log;
    face_prog.reset(gl_link_program(gl_shaders::kFaceVs, gl_shaders::kFaceFs, &log));
    if (!face_prog.get()) return Status::Error(Status::kUnsupported, "GL face shader: " + log);
    flat_prog.reset(gl_link_program(gl_shaders::kFlatVs, gl_shaders::kFlatFs, &log));
    if (!flat_prog.get()) return Status::Error(Status::kUnsupported, "GL parts shader: " + log);
    prog2d.reset(gl_link_program(gl_shaders::k2dVs, gl_shaders::k2dFs, &log));
    if (!prog2d.get()) return Status::Error(Status::kUnsupported, "GL overlay shader: " + log);
    ntex = std::min<int>(opt.textures, int(tex.textures.size()));
    W = camera.width + opt.panel_width;
    H = camera.height;
    parts.set_colours(tex.teeth_bgr, tex.gums_bgr, tex.mouth_bgr);

    // ---- texture atlases and the static per-vertex texture attributes
    const int T = int(mesh.triangles.size());
    std::vector<float> attr(size_t(T) * 3 * 4 * kMaxTextures, 0.f);
    for (int i = 0; i < ntex; ++i) {
      const Texture& tx = tex.textures[size_t(i)];
      // Each crop with a 1-pixel replicated border, side by side, so bilinear sampling near an
      // edge sees the crop's own edge (as the CPU's clamping does), never the other crop.
      cv::Mat d, m;
      cv::copyMakeBorder(
          tx.views[0].bgr.empty() ? cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(0)) : tx.views[0].bgr, d,
          1, 1, 1, 1, cv::BORDER_REPLICATE);
      cv::copyMakeBorder(
          tx.views[1].bgr.empty() ? cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(0)) : tx.views[1].bgr, m,
          1, 1, 1, 1, cv::BORDER_REPLICATE);
      cv::Mat atlas_img(std::max(d.rows, m.rows), d.cols + m.cols, CV_8UC3, cv::Scalar::all(0));
      d.copyTo(atlas_img(cv::Rect(0, 0, d.cols, d.rows)));
      m.copyTo(atlas_img(cv::Rect(d.cols, 0, m.cols, m.rows)));
      const float aw = float(atlas_img.cols), ah = float(atlas_img.rows);
      const float xoff[2] = {1.f, float(d.cols) + 1.f};
      GLuint id = 0;
      glGenTextures(1, &id);
      atlas[i].reset(id);
      glBindTexture(GL_TEXTURE_2D, id);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, atlas_img.cols, atlas_img.rows, 0, GL_BGR,
                   GL_UNSIGNED_BYTE, atlas_img.data);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      for (int t = 0; t < T; ++t) {
        int sv = -1;  // the direct view where it saw the triangle, else the mirror view
        for (int view : {0, 1}) {
          const auto& seen = tx.views[size_t(view)].triangle_seen;
          if (sv < 0 && size_t(t) < seen.size() && seen[size_t(t)]) sv = view;
        }
        for (int k = 0; k < 3; ++k) {
          float* a = &attr[((size_t(t) * 3 + size_t(k)) * kMaxTextures + size_t(i)) * 4];
          a[2] = 1;
          if (sv < 0) continue;
          const ViewTexture& vt = tx.views[size_t(sv)];
          const int vi = mesh.triangles[size_t(t)][size_t(k)];
          const Eigen::Vector2f uv = vt.uv[size_t(vi)];
          const float q = vt.inv_depth[size_t(vi)];
          if (!std::isfinite(uv.x()) || !std::isfinite(q) || q <= 0) continue;
          const float s = (uv.x() + xoff[sv] + 0.5f) / aw, tt = (uv.y() + 1.f + 0.5f) / ah;
          // The surface point Σ bₖXₖ projects in the source camera to Σ bₖzₖpₖ / Σ bₖzₖ (zₖ its
          // depth = 1/q): weight the texture positions by z, divide in the fragment shader.
          const float z = 1.f / q;
          a[0] = s * z, a[1] = tt * z, a[2] = z, a[3] = 1;
        }
      }
    }
    // The three corners must agree on "seen": a corner without uv switches the triangle off.
    for (int t = 0; t < T; ++t)
      for (int i = 0; i < kMaxTextures; ++i) {
        bool all = true;
        for (int k = 0; k < 3; ++k)
          all &= attr[((size_t(t) * 3 + k) * kMaxTextures + i) * 4 + 3] > 0;
        if (!all)
          for (int k = 0; k < 3; ++k) attr[((size_t(t) * 3 + k) * kMaxTextures + i) * 4 + 3] = 0;
      }

    auto gen_buffer = [](GlBuffer* b) {
      GLuint id = 0;
      glGenBuffers(1, &id);
      b->reset(id);
    };
    auto gen_vao = [](GlVertexArray* a) {
      GLuint id = 0;
      glGenVertexArrays(1, &id);
      a->reset(id);
      glBindVertexArray(id);
    };
    // ---- face VAO
    face_pos.assign(size_t(T) * 9, 0.f);
    gen_vao(&face_vao);
    gen_buffer(&face_pos_buf);
    glBindBuffer(GL_ARRAY_BUFFER, face_pos_buf.get());
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(face_pos.size() * 4), nullptr, GL_DYNAMIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
    face_nrm.assign(size_t(T) * 9, 0.f);
    gen_buffer(&face_nrm_buf);
    glBindBuffer(GL_ARRAY_BUFFER, face_nrm_buf.get());
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(face_nrm.size() * 4), nullptr, GL_DYNAMIC_DRAW);
    glEnableVertexAttribArray(6);
    glVertexAttribPointer(6, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
    gen_buffer(&face_attr_buf);
    glBindBuffer(GL_ARRAY_BUFFER, face_attr_buf.get());
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(attr.size() * 4), attr.data(), GL_STATIC_DRAW);
    for (int i = 0; i < kMaxTextures; ++i) {
      glEnableVertexAttribArray(GLuint(1 + i));
      glVertexAttribPointer(GLuint(1 + i), 4, GL_FLOAT, GL_FALSE, kMaxTextures * 16,
                            reinterpret_cast<const void*>(size_t(i) * 16));
    }
    // ---- parts VAO (positions per frame, colours static)
    std::vector<float> col;
    for (const Part* p : parts.all()) {
      part_triangles += int(p->triangles.size());
      for (const Eigen::Vector3f& c : p->triangle_bgr)
        for (int k = 0; k < 3; ++k) col.insert(col.end(), {c[2] / 255, c[1] / 255, c[0] / 255});
    }
    // The head shell (render/head_shell.hpp) after the parts, static, its light baked in.
    std::vector<float> shell_pos;
    HeadShell shell;
    if (opt.head && build_head_shell(mesh, &tex, {}, &shell).ok())
      shell_triangles =
          shell_triangle_arrays(shell, opt.light, opt.light_in_head, &shell_pos, &col);
    part_pos.assign(size_t(part_triangles) * 9, 0.f);
    part_pos.insert(part_pos.end(), shell_pos.begin(), shell_pos.end());
    gen_vao(&part_vao);
    gen_buffer(&part_pos_buf);
    glBindBuffer(GL_ARRAY_BUFFER, part_pos_buf.get());
    // The shell's corners (after the parts') are uploaded here once; draw() updates the parts'.
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(part_pos.size() * 4), part_pos.data(),
                 GL_DYNAMIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
    gen_buffer(&part_col_buf);
    glBindBuffer(GL_ARRAY_BUFFER, part_col_buf.get());
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(col.size() * 4), col.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
    // ---- 2D VAO
    gen_vao(&vao2d);
    gen_buffer(&buf2d);
    glBindBuffer(GL_ARRAY_BUFFER, buf2d.get());
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex2d), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(Vertex2d),
                          reinterpret_cast<const void*>(8));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex2d),
                          reinterpret_cast<const void*>(24));
    glBindVertexArray(0);
    // ---- framebuffer
    GLuint id = 0;
    glGenFramebuffers(1, &id);
    fbo.reset(id);
    glGenRenderbuffers(1, &id);
    colour_rb.reset(id);
    glGenRenderbuffers(1, &id);
    depth_rb.reset(id);
    glBindRenderbuffer(GL_RENDERBUFFER, colour_rb.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, W, H);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, W, H);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.get());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                              colour_rb.get());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                              depth_rb.get());
    const GLenum fs = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (fs != GL_FRAMEBUFFER_COMPLETE) {
      char msg[96];
      std::snprintf(msg, sizeof msg, "GL framebuffer %dx%d incomplete (status 0x%x)", W, H,
                    unsigned(fs));
      return Status::Error(Status::kUnsupported, msg);
    }
    glGenTextures(1, &id);
    panel_tex.reset(id);
    return glGetError() == GL_NO_ERROR
               ? Status::Ok()
               : Status::Error(Status::kUnsupported, "GL error while setting up the renderer");
  }

  void push_rect(float x, float y, float w, float h, const Eigen::Vector4f& c, float u0 = 0,
                 float v0 = 0, float u1 = 0, float v1 = 0) {
    const Vertex2d a{x, y, c[0], c[1], c[2], c[3], u0, v0},
        b{x + w, y, c[0], c[1], c[2], c[3], u1, v0}, d{x, y + h, c[0], c[1], c[2], c[3], u0, v1},
        e{x + w, y + h, c[0], c[1], c[2], c[3], u1, v1};
    v2d.insert(v2d.end(), {a, b, d, b, e, d});
  }

  cv::Rect2f panel_rect() const {
    if (panel_image.empty() || opt.panel_width == 0) return {};
    const float pw = float(opt.panel_width), ph = float(H);
    const float s = std::min(pw / float(panel_image.width), ph / float(panel_image.height));
    const float w = s * float(panel_image.width), h = s * float(panel_image.height);
    return {float(camera.width) + 0.5f * (pw - w), 0.5f * (ph - h), w, h};
  }

  void draw_2d(const Overlay* ov) {
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glViewport(0, 0, W, H);
    glUseProgram(prog2d.get());
    glUniform2f(glGetUniformLocation(prog2d.get(), "size"), float(W), float(H));
    glBindVertexArray(vao2d.get());
    glBindBuffer(GL_ARRAY_BUFFER, buf2d.get());
    const cv::Rect2f pr = panel_rect();
    if (pr.width > 0) {  // the camera picture
      v2d.clear();
      push_rect(pr.x, pr.y, pr.width, pr.height, {1, 1, 1, 1}, 0, 0, 1, 1);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v2d.size() * sizeof(Vertex2d)), v2d.data(),
                   GL_STREAM_DRAW);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, panel_tex.get());
      glUniform1i(glGetUniformLocation(prog2d.get(), "image"), 0);
      glUniform1i(glGetUniformLocation(prog2d.get(), "textured"), 1);
      glDrawArrays(GL_TRIANGLES, 0, GLsizei(v2d.size()));
    }
    glUniform1i(glGetUniformLocation(prog2d.get(), "textured"), 0);
    if (!ov || (ov->rects.empty() && ov->lines.empty())) return;
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    v2d.clear();
    for (const OverlayRect& r : ov->rects) push_rect(r.x, r.y, r.w, r.h, r.rgba);
    const size_t nrect = v2d.size();
    for (const OverlayLine& l : ov->lines) {
      const Eigen::Vector4f& c = l.rgba;
      v2d.push_back({l.a.x() + 0.5f, l.a.y() + 0.5f, c[0], c[1], c[2], c[3], 0, 0});
      v2d.push_back({l.b.x() + 0.5f, l.b.y() + 0.5f, c[0], c[1], c[2], c[3], 0, 0});
    }
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v2d.size() * sizeof(Vertex2d)), v2d.data(),
                 GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(nrect));
    if (v2d.size() > nrect) glDrawArrays(GL_LINES, GLsizei(nrect), GLsizei(v2d.size() - nrect));
    glDisable(GL_BLEND);
  }
};

GlAvatarRenderer::GlAvatarRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GlAvatarRenderer::~GlAvatarRenderer() = default;

Status GlAvatarRenderer::create(const model::FaceModel& model, const FaceMesh& mesh,
                                const TextureSet& textures, const AvatarCamera& camera,
                                const GlAvatarOptions& options,
                                std::unique_ptr<GlAvatarRenderer>* out) {
  std::string why;
  if (!options.check(&why)) return Status::Error(EINVAL, "renderer: " + why);
  if (textures.textures.empty())
    return Status::Error(Status::kBadInput, "renderer: the texture set is empty");
  if (!epoxy_has_gl_extension("GL_ARB_vertex_array_object") && epoxy_gl_version() < 33)
    return Status::Error(Status::kUnsupported, "renderer: needs OpenGL 3.3");
  auto impl = std::make_unique<Impl>(model, mesh, textures, camera, options);
  Status s = impl->build();
  if (!s.ok()) return s;
  out->reset(new GlAvatarRenderer(std::move(impl)));
  return Status::Ok();
}

int GlAvatarRenderer::width() const { return impl_->W; }
int GlAvatarRenderer::height() const { return impl_->H; }
void GlAvatarRenderer::set_mirror(bool mirror) { impl_->camera.mirror = mirror; }
bool GlAvatarRenderer::mirror() const { return impl_->camera.mirror; }
const std::vector<float>& GlAvatarRenderer::alpha() const { return impl_->alpha; }

void GlAvatarRenderer::set_panel_image(const cv::Mat& bgr) {
  Impl& m = *impl_;
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    m.panel_image = cv::Size();
    return;
  }
  m.panel_image = bgr.size();
  cv::Mat c = bgr.isContinuous() ? bgr : bgr.clone();
  glBindTexture(GL_TEXTURE_2D, m.panel_tex.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, c.cols, c.rows, 0, GL_BGR, GL_UNSIGNED_BYTE, c.data);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

Eigen::Vector2f GlAvatarRenderer::panel_pixel(const Eigen::Vector2f& image_px) const {
  const cv::Rect2f r = impl_->panel_rect();
  if (r.width <= 0) return {-1, -1};
  const float s = r.width / float(impl_->panel_image.width);
  return {r.x + (image_px.x() + 0.5f) * s - 0.5f, r.y + (image_px.y() + 0.5f) * s - 0.5f};
}

void GlAvatarRenderer::draw(const model::Params& params, const Overlay* overlay) {
  Impl& m = *impl_;
  m.mesh.vertices(params, &m.v);
  m.parts.pose(m.model, params, m.v);
  blend_weights(m.tex, m.ntex, m.v, &m.alpha);
  // Vertex normals of the posed mesh: area-weighted triangle normals (outward: counter-clockwise
  // seen from outside, as the culling assumes).
  m.vn.assign(m.v.size(), Eigen::Vector3f::Zero());
  for (const auto& tr : m.mesh.triangles) {
    const Eigen::Vector3f& a = m.v[size_t(tr[0])];
    const Eigen::Vector3f c = (m.v[size_t(tr[1])] - a).cross(m.v[size_t(tr[2])] - a);
    for (int i : tr) m.vn[size_t(i)] += c;
  }
  for (Eigen::Vector3f& n : m.vn)
    n = n.squaredNorm() > 0 ? n.normalized() : Eigen::Vector3f(1, 0, 0);
  for (size_t t = 0; t < m.mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int vi = m.mesh.triangles[t][size_t(k)];
      const Eigen::Vector3f& x = m.v[size_t(vi)];
      std::copy(x.data(), x.data() + 3, &m.face_pos[t * 9 + size_t(k) * 3]);
      const Eigen::Vector3f& n = m.vn[size_t(vi)];
      std::copy(n.data(), n.data() + 3, &m.face_nrm[t * 9 + size_t(k) * 3]);
    }
  size_t o = 0;
  for (const Part* p : m.parts.all())
    for (const auto& tr : p->triangles)
      for (int k = 0; k < 3; ++k, o += 3) {
        const Eigen::Vector3f& x = p->vertices[size_t(tr[size_t(k)])];
        std::copy(x.data(), x.data() + 3, &m.part_pos[o]);
      }

  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo.get());
  glViewport(0, 0, m.W, m.H);
  const Eigen::Vector3f bg = m.opt.background_bgr / 255.f;
  glClearColor(bg[2], bg[1], bg[0], 1);
  glClearDepth(1);
  glClearStencil(0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  // The avatar occupies the left camera.width × camera.height pixels.
  glViewport(0, 0, m.camera.width, m.camera.height);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  const Eigen::Matrix4f mvp = m.camera.gl_projection() * m.camera.gl_view();
  // Front faces are counter-clockwise on screen; the mirror flip reverses that.
  glFrontFace(m.camera.mirror ? GL_CW : GL_CCW);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glUseProgram(m.face_prog.get());
  glUniformMatrix4fv(glGetUniformLocation(m.face_prog.get(), "mvp"), 1, GL_FALSE, mvp.data());
  float a[kMaxTextures] = {0, 0, 0, 0, 0};
  for (int i = 0; i < m.ntex && i < int(m.alpha.size()); ++i) a[i] = m.alpha[size_t(i)];
  glUniform1fv(glGetUniformLocation(m.face_prog.get(), "alpha"), kMaxTextures, a);
  glUniform1i(glGetUniformLocation(m.face_prog.get(), "ntex"), m.ntex);
  const Eigen::Vector3f l = m.opt.light_in_head.normalized();
  glUniform3f(glGetUniformLocation(m.face_prog.get(), "light_dir"), l.x(), l.y(), l.z());
  glUniform1f(glGetUniformLocation(m.face_prog.get(), "light"), m.opt.light);
  glUniform1f(glGetUniformLocation(m.face_prog.get(), "light_ref"), l.x());
  for (int i = 0; i < kMaxTextures; ++i) {
    const std::string name = "t" + std::to_string(i);
    glUniform1i(glGetUniformLocation(m.face_prog.get(), name.c_str()), i);
    glActiveTexture(GLenum(GL_TEXTURE0 + i));
    glBindTexture(GL_TEXTURE_2D, i < m.ntex ? m.atlas[i].get() : m.atlas[0].get());
  }
  glBindVertexArray(m.face_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, m.face_pos_buf.get());
  glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(m.face_pos.size() * 4), m.face_pos.data());
  glBindBuffer(GL_ARRAY_BUFFER, m.face_nrm_buf.get());
  glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(m.face_nrm.size() * 4), m.face_nrm.data());
  // Where the face draws, the stencil is 2 (the head shell stays out of it).
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_ALWAYS, 2, 0xff);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(m.mesh.triangles.size() * 3));
  // Mouth parts: double-sided, same depth buffer (the lips hide the cup's rim).
  glDisable(GL_CULL_FACE);
  glUseProgram(m.flat_prog.get());
  glUniformMatrix4fv(glGetUniformLocation(m.flat_prog.get(), "mvp"), 1, GL_FALSE, mvp.data());
  glBindVertexArray(m.part_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, m.part_pos_buf.get());
  glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(size_t(m.part_triangles) * 9 * 4),
                  m.part_pos.data());  // the parts move; the shell after them does not
  // As in the CPU synthesis, the parts show only through the mouth opening: the inner-mouth
  // cup's coverage (whatever its depth) is the stencil. Without it the teeth and the tongue
  // would show where the bead mesh has no skin (the speaker's right cheek).
  const int cup_first =
      int(m.parts.upper_teeth.triangles.size() + m.parts.lower_teeth.triangles.size());
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_ALWAYS, 1, 0xff);
  glStencilOp(GL_REPLACE, GL_REPLACE, GL_REPLACE);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glDepthMask(GL_FALSE);
  glDisable(GL_DEPTH_TEST);
  glDrawArrays(GL_TRIANGLES, GLint(cup_first * 3),
               GLsizei(int(m.parts.inner_mouth.triangles.size()) * 3));
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glEnable(GL_DEPTH_TEST);
  glStencilFunc(GL_EQUAL, 1, 0xff);
  glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(m.part_triangles * 3));
  if (m.shell_triangles > 0) {  // outside the face and the mouth opening, one-sided
    glStencilFunc(GL_EQUAL, 0, 0xff);
    glEnable(GL_CULL_FACE);
    glDrawArrays(GL_TRIANGLES, GLint(m.part_triangles * 3), GLsizei(m.shell_triangles * 3));
  }
  glDisable(GL_STENCIL_TEST);
  m.draw_2d(overlay);
  glBindVertexArray(0);
  glActiveTexture(GL_TEXTURE0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void GlAvatarRenderer::read(cv::Mat* bgr) const {
  const Impl& m = *impl_;
  bgr->create(m.H, m.W, CV_8UC3);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_PACK_ROW_LENGTH, int(bgr->step[0] / 3));
  glReadPixels(0, 0, m.W, m.H, GL_BGR, GL_UNSIGNED_BYTE, bgr->data);
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  cv::flip(*bgr, *bgr, 0);  // GL rows go bottom-up
}

void GlAvatarRenderer::present(int window_width, int window_height) const {
  const Impl& m = *impl_;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo.get());
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glViewport(0, 0, window_width, window_height);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  // Keep the aspect ratio: letterbox into the window.
  const double s = std::min(double(window_width) / m.W, double(window_height) / m.H);
  const int w = int(m.W * s), h = int(m.H * s);
  const int x = (window_width - w) / 2, y = (window_height - h) / 2;
  glBlitFramebuffer(0, 0, m.W, m.H, x, y, x + w, y + h, GL_COLOR_BUFFER_BIT,
                    s == 1.0 ? GL_NEAREST : GL_LINEAR);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
}

}  // namespace mother::render
