#include "gl_context.hpp"

#include <dlfcn.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"

namespace debrislab::render::detail {
namespace {

using ProcAddress = void (*)();

// The context whose entry points GLEW must load (see glXGetProcAddressARB below). One process renders
// through one backend at a time; the pointer is set while that backend's context is current.
const GlContext* g_current_context = nullptr;
ProcAddress (*g_current_get_proc)(const char*) = nullptr;
unsigned g_loader_generation = 0;

void set_loader(const GlContext* context, ProcAddress (*get_proc)(const char*)) {
  if (get_proc != g_current_get_proc) ++g_loader_generation;
  g_current_context = context;
  g_current_get_proc = get_proc;
}

constexpr unsigned GL_RENDERER_ENUM = 0x1F01;
constexpr unsigned GL_VERSION_ENUM = 0x1F02;
using GetStringFn = const unsigned char* (*)(unsigned);

/// Opens `soname`, or the file named by the environment variable `override` (a Mesa built elsewhere).
void* open_library(const char* soname, const char* override, const char* package, const char* backend_name) {
  const char* chosen = std::getenv(override);
  if (chosen == nullptr || *chosen == '\0') chosen = soname;
  void* handle = dlopen(chosen, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    throw RunError(fmt::format(
        "cannot create an OpenGL context with --gl-backend {}: {} is missing ({}); install the Debian "
        "package {} (tools/install-deps.sh lists it)",
        backend_name, chosen, dlerror(), package));
  }
  return handle;
}

template <typename Fn>
Fn load_symbol(void* library, const char* name, const char* soname) {
  void* symbol = dlsym(library, name);
  if (symbol == nullptr) {
    throw RunError(fmt::format("{} has no symbol {}: the installed Mesa is too old", soname, name));
  }
  return reinterpret_cast<Fn>(symbol);
}

// ---------------------------------------------------------------------------------------------------- EGL

struct EglApi {
  void* library = nullptr;
  PFNEGLGETPROCADDRESSPROC get_proc_address = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLTERMINATEPROC terminate = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config = nullptr;
  PFNEGLBINDAPIPROC bind_api = nullptr;
  PFNEGLCREATECONTEXTPROC create_context = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context = nullptr;
  PFNEGLMAKECURRENTPROC make_current = nullptr;
  PFNEGLGETCURRENTCONTEXTPROC get_current_context = nullptr;
  PFNEGLGETERRORPROC get_error = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display = nullptr;
};

EglApi* g_egl = nullptr;

ProcAddress egl_get_proc(const char* name) {
  return g_egl->get_proc_address(name);
}

class EglContext final : public GlContext {
 public:
  EglContext() {
    constexpr const char* soname = "libEGL.so.1";
    api_.library = open_library(soname, "DEBRISLAB_EGL_LIBRARY", "libegl1", "egl");
    api_.get_proc_address = load_symbol<PFNEGLGETPROCADDRESSPROC>(api_.library, "eglGetProcAddress", soname);
    api_.initialize = load_symbol<PFNEGLINITIALIZEPROC>(api_.library, "eglInitialize", soname);
    api_.terminate = load_symbol<PFNEGLTERMINATEPROC>(api_.library, "eglTerminate", soname);
    api_.choose_config = load_symbol<PFNEGLCHOOSECONFIGPROC>(api_.library, "eglChooseConfig", soname);
    api_.bind_api = load_symbol<PFNEGLBINDAPIPROC>(api_.library, "eglBindAPI", soname);
    api_.create_context = load_symbol<PFNEGLCREATECONTEXTPROC>(api_.library, "eglCreateContext", soname);
    api_.destroy_context = load_symbol<PFNEGLDESTROYCONTEXTPROC>(api_.library, "eglDestroyContext", soname);
    api_.make_current = load_symbol<PFNEGLMAKECURRENTPROC>(api_.library, "eglMakeCurrent", soname);
    api_.get_current_context =
        load_symbol<PFNEGLGETCURRENTCONTEXTPROC>(api_.library, "eglGetCurrentContext", soname);
    api_.get_error = load_symbol<PFNEGLGETERRORPROC>(api_.library, "eglGetError", soname);
    api_.get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(api_.get_proc_address("eglGetPlatformDisplayEXT"));
    constexpr const char* driver_hint =
        "Mesa's EGL driver is missing or cannot start; install the Debian packages libegl-mesa0, libgbm1 "
        "and libgl1-mesa-dri (llvmpipe), or try --gl-backend osmesa";
    if (api_.get_platform_display == nullptr) {
      throw RunError(fmt::format("EGL has no eglGetPlatformDisplayEXT: {}", driver_hint));
    }
    // The surfaceless platform needs no X server, no GPU and no device node.
    display_ = api_.get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0;
    EGLint minor = 0;
    if (display_ == EGL_NO_DISPLAY || api_.initialize(display_, &major, &minor) != EGL_TRUE) {
      throw RunError(fmt::format("EGL surfaceless display failed (EGL error 0x{:x}): {}", api_.get_error(),
                                 driver_hint));
    }
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE,
                                        EGL_PBUFFER_BIT,
                                        EGL_RED_SIZE,
                                        8,
                                        EGL_GREEN_SIZE,
                                        8,
                                        EGL_BLUE_SIZE,
                                        8,
                                        EGL_ALPHA_SIZE,
                                        8,
                                        EGL_DEPTH_SIZE,
                                        24,
                                        EGL_RENDERABLE_TYPE,
                                        EGL_OPENGL_BIT,
                                        EGL_NONE};
    EGLConfig config = nullptr;
    EGLint config_count = 0;
    if (api_.choose_config(display_, config_attributes, &config, 1, &config_count) != EGL_TRUE ||
        config_count < 1) {
      throw RunError(fmt::format("EGL found no RGBA8 / depth 24 OpenGL config: {}", driver_hint));
    }
    api_.bind_api(EGL_OPENGL_API);
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         3,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         2,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    context_ = api_.create_context(display_, config, EGL_NO_CONTEXT, context_attributes);
    if (context_ == EGL_NO_CONTEXT) {
      throw RunError(fmt::format("EGL could not create an OpenGL 3.2 core context (EGL error 0x{:x}): {}",
                                 api_.get_error(), driver_hint));
    }
    g_egl = &api_;
  }

  ~EglContext() override {
    if (g_current_context == this) set_loader(nullptr, nullptr);
    api_.make_current(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    api_.destroy_context(display_, context_);
    api_.terminate(display_);
    if (g_egl == &api_) g_egl = nullptr;
    // The library stays loaded: Mesa registers atexit handlers that must still find their code.
  }

  void make_current(int /*width*/, int /*height*/) override {
    if (api_.get_current_context() != context_ &&
        api_.make_current(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
      throw RunError(fmt::format("eglMakeCurrent failed (EGL error 0x{:x})", api_.get_error()));
    }
    g_egl = &api_;
    set_loader(this, &egl_get_proc);
  }

  bool is_current() const override { return api_.get_current_context() == context_; }
  GlBackend backend() const override { return GlBackend::egl; }

 private:
  EglApi api_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

// ------------------------------------------------------------------------------------------------- OSMesa

using OsMesaCreateContextAttribsFn = OSMesaContext (*)(const int*, OSMesaContext);
using OsMesaDestroyContextFn = void (*)(OSMesaContext);
using OsMesaMakeCurrentFn = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
using OsMesaGetCurrentContextFn = OSMesaContext (*)();
using OsMesaGetProcAddressFn = OSMESAproc (*)(const char*);

OsMesaGetProcAddressFn g_osmesa_get_proc_address = nullptr;

ProcAddress osmesa_get_proc(const char* name) {
  return g_osmesa_get_proc_address(name);
}

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext() {
    constexpr const char* soname = "libOSMesa.so.8";
    library_ = open_library(soname, "DEBRISLAB_OSMESA_LIBRARY", "libosmesa6", "osmesa");
    create_ = load_symbol<OsMesaCreateContextAttribsFn>(library_, "OSMesaCreateContextAttribs", soname);
    destroy_ = load_symbol<OsMesaDestroyContextFn>(library_, "OSMesaDestroyContext", soname);
    make_current_ = load_symbol<OsMesaMakeCurrentFn>(library_, "OSMesaMakeCurrent", soname);
    get_current_ = load_symbol<OsMesaGetCurrentContextFn>(library_, "OSMesaGetCurrentContext", soname);
    get_proc_ = load_symbol<OsMesaGetProcAddressFn>(library_, "OSMesaGetProcAddress", soname);
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              2,
                              0};
    context_ = create_(attributes, nullptr);
    if (context_ == nullptr) {
      throw RunError(
          "OSMesa could not create an OpenGL 3.2 core context: its llvmpipe driver is missing or too old; "
          "reinstall the Debian package libosmesa6, or use --gl-backend egl");
    }
  }

  ~OsMesaContext() override {
    if (g_current_context == this) set_loader(nullptr, nullptr);
    destroy_(context_);
  }

  void make_current(int width, int height) override {
    // VTK draws into its own framebuffer objects; the OSMesa buffer only has to exist, so it is allocated
    // once at the largest size asked for.
    const bool grow = width > buffer_width_ || height > buffer_height_;
    if (grow) {
      buffer_width_ = std::max(width, buffer_width_);
      buffer_height_ = std::max(height, buffer_height_);
      buffer_.assign(static_cast<std::size_t>(buffer_width_) * buffer_height_ * 4, 0);
    }
    if (grow || get_current_() != context_) {
      if (make_current_(context_, buffer_.data(), GL_UNSIGNED_BYTE, buffer_width_, buffer_height_) !=
          GL_TRUE) {
        throw RunError(
            fmt::format("OSMesaMakeCurrent failed for a {} x {} buffer", buffer_width_, buffer_height_));
      }
    }
    g_osmesa_get_proc_address = get_proc_;
    set_loader(this, &osmesa_get_proc);
  }

  bool is_current() const override { return get_current_() == context_; }
  GlBackend backend() const override { return GlBackend::osmesa; }

 private:
  void* library_ = nullptr;
  OsMesaCreateContextAttribsFn create_ = nullptr;
  OsMesaDestroyContextFn destroy_ = nullptr;
  OsMesaMakeCurrentFn make_current_ = nullptr;
  OsMesaGetCurrentContextFn get_current_ = nullptr;
  OsMesaGetProcAddressFn get_proc_ = nullptr;
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
  int buffer_width_ = 0;
  int buffer_height_ = 0;
};

}  // namespace

void* resolve_gl_entry(const char* name) {
  if (g_current_get_proc != nullptr) return reinterpret_cast<void*>(g_current_get_proc(name));
  return dlsym(RTLD_NEXT, name);
}

unsigned gl_loader_generation() {
  return g_loader_generation;
}

std::string GlContext::renderer_name() const {
  if (g_current_get_proc == nullptr) return "none";
  auto get_string = reinterpret_cast<GetStringFn>(g_current_get_proc("glGetString"));
  const unsigned char* name = get_string != nullptr ? get_string(GL_RENDERER_ENUM) : nullptr;
  return name != nullptr ? reinterpret_cast<const char*>(name) : "unknown";
}

std::unique_ptr<GlContext> create_gl_context(GlBackend backend) {
  link_gl_forwarders();
  std::unique_ptr<GlContext> context;
  if (backend == GlBackend::egl) {
    context = std::make_unique<EglContext>();
  } else {
    context = std::make_unique<OsMesaContext>();
  }
  context->make_current(16, 16);
  // A context whose entry points do not resolve draws a silent black image: refuse it here.
  auto get_string = reinterpret_cast<GetStringFn>(g_current_get_proc("glGetString"));
  if (get_string == nullptr || get_string(GL_VERSION_ENUM) == nullptr) {
    throw RunError(
        fmt::format("the {} context was created but glGetString(GL_VERSION) returns nothing: "
                    "GL entry points do not reach Mesa",
                    to_string(backend)));
  }
  return context;
}

}  // namespace debrislab::render::detail

// Debian's GLEW is a GLX build. Two exported symbols in the executable make it work on our contexts
// (docs/rendering.md); they live in this file because the renderer always links it, so a static
// debrislab_render still brings them into the executable's symbol table (ENABLE_EXPORTS ON).
extern "C" {

/// GLEW loads every entry point, even glGetString, through glXGetProcAddressARB: hand it the current
/// backend's loader, and the real GLX one otherwise.
__attribute__((visibility("default"))) debrislab::render::detail::ProcAddress glXGetProcAddressARB(
    const unsigned char* name) {
  using debrislab::render::detail::g_current_get_proc;
  if (g_current_get_proc != nullptr) return g_current_get_proc(reinterpret_cast<const char*>(name));
  using GlxGetProcFn = void (*(*)(const unsigned char*))();
  static auto real = reinterpret_cast<GlxGetProcFn>(dlsym(RTLD_NEXT, "glXGetProcAddressARB"));
  return real != nullptr ? real(name) : nullptr;
}

/// glewInit() ends in glxewInit(), which fails without an X display (and VTK then logs an error on every
/// render): there are no GLX extensions to load here.
__attribute__((visibility("default"))) unsigned glxewInit() {
  return 0;
}
}
