// gl_context.h: a headless OpenGL ES 3.0 context (EGL on Mesa's surfaceless
// platform, no window and no default framebuffer: render into FBOs) and the few GL
// object helpers bench_llvmpipe needs. Header-only; every failure throws
// GlUnavailable with a one-line message.
#pragma once

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace glbench {

/// EGL or OpenGL ES is missing or failed (the bench exits with code 2).
struct GlUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Whether the space-separated extension list `list` names `ext`.
inline bool has_extension(const char* list, std::string_view ext) {
  if (!list) return false;
  for (std::string_view rest(list); !rest.empty();) {
    const size_t end = rest.find(' ');
    if (rest.substr(0, end) == ext) return true;
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
  return false;
}

/// A current OpenGL ES 3.0 context on EGL_PLATFORM_SURFACELESS_MESA, made current on
/// the calling thread for its lifetime. Mesa's environment variables (LP_NUM_THREADS,
/// LIBGL_ALWAYS_SOFTWARE, GALLIUM_DRIVER) must be set before it is created.
class HeadlessContext {
 public:
  HeadlessContext() {
    try {
      init();
    } catch (...) {
      release();
      throw;
    }
  }
  ~HeadlessContext() { release(); }
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  /// GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  std::string renderer() const { return gl_string(GL_RENDERER); }
  /// GL_VERSION, e.g. "OpenGL ES 3.2 Mesa 25.0.7-2~bpo12+1".
  std::string version() const { return gl_string(GL_VERSION); }

 private:
  void init() {
    // the platform: client extensions are queried on EGL_NO_DISPLAY
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!has_extension(client, "EGL_EXT_platform_base") || !has_extension(client, "EGL_MESA_platform_surfaceless"))
      throw GlUnavailable(
          "EGL has no surfaceless platform (EGL_MESA_platform_surfaceless); is Mesa's EGL "
          "(libegl-mesa0) installed?");
    const auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_platform_display) throw GlUnavailable("EGL: eglGetPlatformDisplayEXT is missing");
    display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, &major, &minor))
      throw GlUnavailable("EGL: cannot initialize the surfaceless display (error " + eglErrorHex() +
                          "); is libgl1-mesa-dri installed?");
    initialized_ = true;
    const char* ext = eglQueryString(display_, EGL_EXTENSIONS);
    if (!has_extension(ext, "EGL_KHR_surfaceless_context"))
      throw GlUnavailable("EGL: the display lacks EGL_KHR_surfaceless_context");
    if (!eglBindAPI(EGL_OPENGL_ES_API)) throw GlUnavailable("EGL: OpenGL ES is not supported");

    // the context: no config needed when the display allows it
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!has_extension(ext, "EGL_KHR_no_config_context")) {
      const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE, EGL_DONT_CARE, EGL_NONE};
      EGLint n = 0;
      if (!eglChooseConfig(display_, want, &config, 1, &n) || n < 1)
        throw GlUnavailable("EGL: no OpenGL ES 3 config on the surfaceless display");
    }
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, attribs);
    if (context_ == EGL_NO_CONTEXT)
      throw GlUnavailable("EGL: cannot create an OpenGL ES 3.0 context (error " + eglErrorHex() + ")");
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw GlUnavailable("EGL: cannot make the context current (error " + eglErrorHex() + ")");
  }

  void release() {
    if (context_ != EGL_NO_CONTEXT) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display_, context_);
      context_ = EGL_NO_CONTEXT;
    }
    if (initialized_) eglTerminate(display_);
    initialized_ = false;
    eglReleaseThread();
  }

  static std::string gl_string(GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return s ? s : "";
  }

  static std::string eglErrorHex() {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%04X", unsigned(eglGetError()));
    return buf;
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  bool initialized_ = false;
};

/// Throws GlUnavailable naming `what` when GL has recorded an error.
inline void check_gl(const char* what) {
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%04X", unsigned(e));
    throw GlUnavailable(std::string("GL error ") + buf + " in " + what);
  }
}

/// An owned GL object name, deleted by `destroy` (one of the deleters below).
class GlName {
 public:
  using Deleter = void (*)(GLuint);
  GlName() = default;
  GlName(GLuint name, Deleter destroy) : name_(name), destroy_(destroy) {}
  GlName(GlName&& o) noexcept : name_(std::exchange(o.name_, 0)), destroy_(o.destroy_) {}
  GlName& operator=(GlName&& o) noexcept {
    std::swap(name_, o.name_);
    std::swap(destroy_, o.destroy_);
    return *this;
  }
  ~GlName() {
    if (name_) destroy_(name_);
  }
  GLuint get() const { return name_; }

 private:
  GLuint name_ = 0;
  Deleter destroy_ = nullptr;
};

/// Creators of owned names, one per object kind.
inline GlName gen_buffer() {
  GLuint n = 0;
  glGenBuffers(1, &n);
  return {n, [](GLuint x) { glDeleteBuffers(1, &x); }};
}
inline GlName gen_vertex_array() {
  GLuint n = 0;
  glGenVertexArrays(1, &n);
  return {n, [](GLuint x) { glDeleteVertexArrays(1, &x); }};
}
inline GlName gen_texture() {
  GLuint n = 0;
  glGenTextures(1, &n);
  return {n, [](GLuint x) { glDeleteTextures(1, &x); }};
}
inline GlName gen_framebuffer() {
  GLuint n = 0;
  glGenFramebuffers(1, &n);
  return {n, [](GLuint x) { glDeleteFramebuffers(1, &x); }};
}
inline GlName gen_renderbuffer() {
  GLuint n = 0;
  glGenRenderbuffers(1, &n);
  return {n, [](GLuint x) { glDeleteRenderbuffers(1, &x); }};
}

/// Compiles and links a GLSL ES program; throws GlUnavailable with the info log.
inline GlName link_program(const std::string& vertex_source, const std::string& fragment_source, const char* name) {
  const auto compile = [&](GLenum kind, const std::string& src) {
    const GLuint s = glCreateShader(kind);
    const char* p = src.c_str();
    glShaderSource(s, 1, &p, nullptr);
    glCompileShader(s);
    GLint ok = GL_FALSE;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[1024] = {};
      glGetShaderInfoLog(s, sizeof log, nullptr, log);
      glDeleteShader(s);
      for (char& c : log)
        if (c == '\n') c = ' ';
      throw GlUnavailable(std::string("GLSL: the ") + (kind == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                          " shader of '" + name + "' does not compile: " + log);
    }
    return s;
  };
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex_source);
  GLuint fs = 0;
  try {
    fs = compile(GL_FRAGMENT_SHADER, fragment_source);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  GlName prog(glCreateProgram(), [](GLuint x) { glDeleteProgram(x); });
  glAttachShader(prog.get(), vs);
  glAttachShader(prog.get(), fs);
  glLinkProgram(prog.get());
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(prog.get(), GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetProgramInfoLog(prog.get(), sizeof log, nullptr, log);
    throw GlUnavailable(std::string("GLSL: program '") + name + "' does not link: " + log);
  }
  return prog;
}

}  // namespace glbench
