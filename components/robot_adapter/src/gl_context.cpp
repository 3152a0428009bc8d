#include "mimic/robot_adapter/gl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <mutex>
#include <vector>

namespace mimic::robot_adapter {
namespace {

// One process, one GL library: once one has been made global, the other cannot be used.
std::mutex g_mutex;
std::string g_global_api;  // "" until a context was made

template <class F>
F sym(void* h, const char* name) {
  return reinterpret_cast<F>(dlsym(h, name));
}

class EglContext final : public GlContext {
 public:
  const char* api() const override { return "egl"; }
  ~EglContext() override {
    if (make_ && display_ != EGL_NO_DISPLAY)
      make_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (destroy_ && context_ != EGL_NO_CONTEXT) destroy_(display_, context_);
    if (terminate_ && display_ != EGL_NO_DISPLAY) terminate_(display_);
  }
  static Expected<std::unique_ptr<GlContext>> create() {
    void* h = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
    if (h == nullptr) return fail(std::string("EGL: ") + dlerror());
    auto c = std::make_unique<EglContext>();
    auto gpa = sym<PFNEGLGETPROCADDRESSPROC>(h, "eglGetProcAddress");
    auto init = sym<PFNEGLINITIALIZEPROC>(h, "eglInitialize");
    auto choose = sym<PFNEGLCHOOSECONFIGPROC>(h, "eglChooseConfig");
    auto bind = sym<PFNEGLBINDAPIPROC>(h, "eglBindAPI");
    auto create_ctx = sym<PFNEGLCREATECONTEXTPROC>(h, "eglCreateContext");
    auto get_error = sym<PFNEGLGETERRORPROC>(h, "eglGetError");
    c->make_ = sym<PFNEGLMAKECURRENTPROC>(h, "eglMakeCurrent");
    c->destroy_ = sym<PFNEGLDESTROYCONTEXTPROC>(h, "eglDestroyContext");
    c->terminate_ = sym<PFNEGLTERMINATEPROC>(h, "eglTerminate");
    if (!gpa || !init || !choose || !bind || !create_ctx || !get_error || !c->make_) {
      return fail("EGL: libEGL lacks core entry points");
    }
    auto get_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(gpa("eglGetPlatformDisplayEXT"));
    if (!get_display) return fail("EGL: no eglGetPlatformDisplayEXT");
    c->display_ = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (c->display_ == EGL_NO_DISPLAY) return fail("EGL: no surfaceless display");
    EGLint major = 0, minor = 0;
    if (!init(c->display_, &major, &minor)) {
      c->display_ = EGL_NO_DISPLAY;
      return fail("EGL: eglInitialize failed (error 0x" + std::to_string(get_error()) + ")");
    }
    const EGLint attr[] = {EGL_RED_SIZE,
                           8,
                           EGL_GREEN_SIZE,
                           8,
                           EGL_BLUE_SIZE,
                           8,
                           EGL_DEPTH_SIZE,
                           24,
                           EGL_SURFACE_TYPE,
                           EGL_PBUFFER_BIT,
                           EGL_RENDERABLE_TYPE,
                           EGL_OPENGL_BIT,
                           EGL_NONE};
    EGLConfig cfg{};
    EGLint n = 0;
    if (!choose(c->display_, attr, &cfg, 1, &n) || n < 1)
      return fail("EGL: no RGB8 + depth24 OpenGL config");
    if (!bind(EGL_OPENGL_API)) return fail("EGL: desktop OpenGL API not available");
    c->context_ = create_ctx(c->display_, cfg, EGL_NO_CONTEXT, nullptr);
    if (c->context_ == EGL_NO_CONTEXT) return fail("EGL: eglCreateContext failed");
    if (!c->make_(c->display_, EGL_NO_SURFACE, EGL_NO_SURFACE, c->context_))
      return fail("EGL: eglMakeCurrent failed");
    // MuJoCo's loader looks eglGetProcAddress up in the global namespace.
    if (dlopen("libEGL.so.1", RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL) == nullptr)
      return fail("EGL: cannot promote");
    return std::unique_ptr<GlContext>(std::move(c));
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  PFNEGLMAKECURRENTPROC make_ = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_ = nullptr;
  PFNEGLTERMINATEPROC terminate_ = nullptr;
};

class OsMesaContext final : public GlContext {
 public:
  const char* api() const override { return "osmesa"; }
  ~OsMesaContext() override {
    if (destroy_ && ctx_) destroy_(ctx_);
  }
  static Expected<std::unique_ptr<GlContext>> create(int width, int height) {
    void* h = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_GLOBAL);
    if (h == nullptr) h = dlopen("libOSMesa.so", RTLD_NOW | RTLD_GLOBAL);
    if (h == nullptr) return fail(std::string("OSMesa: ") + dlerror());
    auto c = std::make_unique<OsMesaContext>();
    auto create_ctx = sym<decltype(&OSMesaCreateContextExt)>(h, "OSMesaCreateContextExt");
    auto make = sym<decltype(&OSMesaMakeCurrent)>(h, "OSMesaMakeCurrent");
    c->destroy_ = sym<decltype(&OSMesaDestroyContext)>(h, "OSMesaDestroyContext");
    if (!create_ctx || !make) return fail("OSMesa: library lacks entry points");
    c->ctx_ = create_ctx(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!c->ctx_) return fail("OSMesa: OSMesaCreateContextExt failed");
    // MuJoCo renders into its own framebuffer object; this buffer only backs the default one.
    c->buffer_.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 4);
    if (!make(c->ctx_, c->buffer_.data(), GL_UNSIGNED_BYTE, width, height))
      return fail("OSMesa: make current failed");
    return std::unique_ptr<GlContext>(std::move(c));
  }

 private:
  OSMesaContext ctx_ = nullptr;
  decltype(&OSMesaDestroyContext) destroy_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

Expected<std::unique_ptr<GlContext>> GlContext::create(const std::string& api, int width,
                                                       int height) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (api != "auto" && api != "egl" && api != "osmesa") return fail("unknown GL api '" + api + "'");
  std::string errors;
  const bool egl_ok = g_global_api.empty() || g_global_api == "egl";
  const bool osmesa_ok = g_global_api.empty() || g_global_api == "osmesa";
  if ((api == "auto" || api == "egl") && egl_ok) {
    auto c = EglContext::create();
    if (c) {
      g_global_api = "egl";
      return c;
    }
    errors = c.error().message;
  }
  if ((api == "auto" || api == "osmesa") && osmesa_ok) {
    auto c = OsMesaContext::create(std::max(width, 1), std::max(height, 1));
    if (c) {
      g_global_api = "osmesa";
      return c;
    }
    errors += (errors.empty() ? "" : "; ") + c.error().message;
  }
  if (errors.empty())
    errors = "this process already uses " + g_global_api + " (one GL library per process)";
  return fail("no OpenGL context: " + errors);
}

}  // namespace mimic::robot_adapter
