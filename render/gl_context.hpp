// render/gl_context.hpp — a GLFW window with an OpenGL 3.3 core context (visible for the avatar
// window, invisible for offscreen rendering), and RAII for the few GL objects the renderer uses.
//
//   std::unique_ptr<render::GlContext> gl;
//   base::Status s = render::GlContext::create({.visible = false, .width = 640,
//                                                  .height = 480}, &gl);
//   if (!s.ok()) ... // no display, no GL 3.3: s.message says which (and suggests xvfb-run)
//   // the context is current on this thread; GL calls may follow (epoxy resolves them)
//
// Pitfalls: GLFW must be used from the main thread only (window creation, events) — run the
// tracker elsewhere and feed the window through AvatarFeed. Include <epoxy/gl.h> before GLFW
// (GLFW_INCLUDE_NONE). Under Xvfb, Mesa's llvmpipe gives a 4.5 core context: fine, but slow
// for large windows; keep the window small. GL objects must be destroyed while their context is
// current (destroy the renderer before the context).
#pragma once

#include <epoxy/gl.h>

#include <memory>
#include <string>

#include "base/status.hpp"

struct GLFWwindow;

namespace mother::render {

struct GlContextOptions {
  bool visible = true;            // false: an invisible window (offscreen rendering)
  int width = 640, height = 480;  // window size, screen pixels (1–8192)
  std::string title = "mother";
  bool vsync = true;  // swap interval 1 (visible windows); false: as fast as possible
  bool check(std::string* why) const;
};

class GlContext {
 public:
  // Initialises GLFW (once per process), opens the window, makes its context current.
  static base::Status create(const GlContextOptions& options, std::unique_ptr<GlContext>* out);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  GLFWwindow* window() const { return window_; }
  void make_current();
  // GL_RENDERER / GL_VERSION strings ("llvmpipe (LLVM 15.0.6, 256 bits)", "4.5 (Core Profile)…").
  const std::string& renderer() const { return renderer_; }
  const std::string& version() const { return version_; }

 private:
  GlContext() = default;
  GLFWwindow* window_ = nullptr;
  std::string renderer_, version_;
};

// True when a display looks usable (DISPLAY or WAYLAND_DISPLAY set); *why says what is missing.
// GlContext::create may still fail (no GL 3.3): check its Status.
bool display_available(std::string* why);

// ---- RAII for GL names (the context must be current when they are destroyed).
template <void (*Delete)(GLuint)>
class GlName {
 public:
  GlName() = default;
  explicit GlName(GLuint id) : id_(id) {}
  ~GlName() { reset(); }
  GlName(GlName&& o) noexcept : id_(o.id_) { o.id_ = 0; }
  GlName& operator=(GlName&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = 0;
    }
    return *this;
  }
  GLuint get() const { return id_; }
  void reset(GLuint id = 0) {
    if (id_) Delete(id_);
    id_ = id;
  }

 private:
  GLuint id_ = 0;
};
void gl_delete_buffer(GLuint id);
void gl_delete_vertex_array(GLuint id);
void gl_delete_texture(GLuint id);
void gl_delete_program(GLuint id);
void gl_delete_framebuffer(GLuint id);
void gl_delete_renderbuffer(GLuint id);
using GlBuffer = GlName<gl_delete_buffer>;
using GlVertexArray = GlName<gl_delete_vertex_array>;
using GlTexture = GlName<gl_delete_texture>;
using GlProgram = GlName<gl_delete_program>;
using GlFramebuffer = GlName<gl_delete_framebuffer>;
using GlRenderbuffer = GlName<gl_delete_renderbuffer>;

// Compiles and links a vertex + fragment shader pair; on failure returns 0 and the info log.
GLuint gl_link_program(const char* vertex_src, const char* fragment_src, std::string* log);

}  // namespace mother::render
