#pragma once
// A headless OpenGL context for MuJoCo's offscreen renderer: EGL (Mesa's surfaceless platform)
// or OSMesa. Both libraries are loaded with dlopen, never linked: MuJoCo 2.2's GL loader takes
// the first of eglGetProcAddress / OSMesaGetProcAddress it finds in the process, so only the
// library whose context was made may be globally visible. The context belongs to the thread
// that created it.
#include <memory>
#include <string>

#include "mimic/core/expected.hpp"

namespace mimic::robot_adapter {

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual const char* api() const = 0;  // "egl" or "osmesa"
  // Creates a context and makes it current on the calling thread. api: auto | egl | osmesa
  // (auto tries EGL first, then OSMesa).
  static Expected<std::unique_ptr<GlContext>> create(const std::string& api, int width, int height);
};

}  // namespace mimic::robot_adapter
