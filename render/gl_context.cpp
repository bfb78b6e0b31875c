// render/gl_context.cpp — GLFW window + GL 3.3 core context, GL name RAII, shader linking.
#include "render/gl_context.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <cstring>
#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#include <link.h>
#endif
#include <mutex>

namespace mother::render {

using base::Status;

namespace {

std::mutex g_mu;
int g_contexts = 0;        // live GlContexts; GLFW is terminated when the last one goes
std::string g_last_error;  // GLFW's last error description (GLFW reports through a callback)

void on_glfw_error(int code, const char* description) {
  g_last_error = std::string(description ? description : "unknown") + " (GLFW error " +
                 std::to_string(code) + ")";
}

}  // namespace

bool GlContextOptions::check(std::string* why) const {
  if (width < 1 || width > 8192 || height < 1 || height > 8192) {
    if (why) *why = "window size must be in 1..8192";
    return false;
  }
  return true;
}

bool display_available(std::string* why) {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  if ((x && *x) || (w && *w)) return true;
  if (why)
    *why =
        "no display (DISPLAY is not set): run under a desktop session or "
        "`xvfb-run -a mother ...`";
  return false;
}

#if defined(__SANITIZE_ADDRESS__)
// Sanitizer builds only: pin the DRI drivers Mesa has loaded (RTLD_NODELETE), so they stay mapped
// until exit. Why: Mesa dlcloses its driver when the last context goes; LeakSanitizer attributes
// leaks to modules by address at exit, so the driver's own small leaks would show as "<unknown
// module>" frames that scripts/lsan.supp cannot name (its swrast_dri.so entry then matches).
static int pin_dri(dl_phdr_info* info, size_t, void*) {
  if (info->dlpi_name && std::strstr(info->dlpi_name, "_dri.so"))
    dlopen(info->dlpi_name, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);  // a reference never closed
  return 0;
}
static void pin_dri_drivers() { dl_iterate_phdr(pin_dri, nullptr); }
#else
static void pin_dri_drivers() {}
#endif

Status GlContext::create(const GlContextOptions& options, std::unique_ptr<GlContext>* out) {
  std::string why;
  if (!options.check(&why)) return Status::Error(EINVAL, "window: " + why);
  if (!display_available(&why)) return Status::Error(ENODEV, why);
  std::lock_guard<std::mutex> lock(g_mu);
  glfwSetErrorCallback(on_glfw_error);
  if (g_contexts == 0 && !glfwInit())
    return Status::Error(ENODEV, "cannot initialise GLFW: " + g_last_error +
                                     " — is the display reachable? (or run under `xvfb-run -a`)");
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  GLFWwindow* w =
      glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
  if (!w) {
    if (g_contexts == 0) glfwTerminate();
    return Status::Error(Status::kUnsupported,
                         "cannot open an OpenGL 3.3 core window: " + g_last_error);
  }
  ++g_contexts;
  pin_dri_drivers();
  std::unique_ptr<GlContext> c(new GlContext());
  c->window_ = w;
  glfwMakeContextCurrent(w);
  glfwSwapInterval(options.visible && options.vsync ? 1 : 0);
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  c->renderer_ = r ? r : "?";
  c->version_ = v ? v : "?";
  *out = std::move(c);
  return Status::Ok();
}

GlContext::~GlContext() {
  std::lock_guard<std::mutex> lock(g_mu);
  if (window_) glfwDestroyWindow(window_);
  if (--g_contexts == 0) glfwTerminate();
}

void GlContext::make_current() { glfwMakeContextCurrent(window_); }

void gl_delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
void gl_delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
void gl_delete_texture(GLuint id) { glDeleteTextures(1, &id); }
void gl_delete_program(GLuint id) { glDeleteProgram(id); }
void gl_delete_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void gl_delete_renderbuffer(GLuint id) { glDeleteRenderbuffers(1, &id); }

namespace {

GLuint compile(GLenum kind, const char* src, std::string* log) {
  GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buf[2048];
    GLsizei n = 0;
    glGetShaderInfoLog(s, sizeof buf, &n, buf);
    *log = std::string(kind == GL_VERTEX_SHADER ? "vertex" : "fragment") +
           " shader: " + std::string(buf, size_t(n));
    glDeleteShader(s);
    return 0;
  }
  return s;
}

}  // namespace

GLuint gl_link_program(const char* vertex_src, const char* fragment_src, std::string* log) {
  GLuint vs = compile(GL_VERTEX_SHADER, vertex_src, log);
  if (!vs) return 0;
  GLuint fs = compile(GL_FRAGMENT_SHADER, fragment_src, log);
  if (!fs) {
    glDeleteShader(vs);
    return 0;
  }
  GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char buf[2048];
    GLsizei n = 0;
    glGetProgramInfoLog(p, sizeof buf, &n, buf);
    *log = "link: " + std::string(buf, size_t(n));
    glDeleteProgram(p);
    return 0;
  }
  return p;
}

}  // namespace mother::render
