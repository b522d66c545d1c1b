#include "sim/gl/context.hpp"

#include <epoxy/egl.h>
#include <epoxy/gl.h>
// GLFW after epoxy: epoxy provides the GL declarations, GLFW must not include its own.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <string>

#include "engine/core/error.hpp"

namespace eta::sim {
namespace {

std::string EglErrorName(EGLint code) {
  switch (code) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error 0x" + std::to_string(code);
  }
}

[[noreturn]] void FailEgl(const char* call) {
  Fail(ErrorKind::kResource, "headless OpenGL context",
       std::string(call) + " failed (" + EglErrorName(eglGetError()) +
           "); is Mesa's EGL installed (libegl-mesa0, libgl1-mesa-dri)?");
}

class HeadlessContext final : public GlContext {
 public:
  HeadlessContext() {
    if (!epoxy_has_egl()) {
      Fail(ErrorKind::kResource, "headless OpenGL context", "libEGL could not be loaded");
    }
    // Plain eglGetDisplay(EGL_DEFAULT_DISPLAY) needs X on Mesa; the surfaceless platform does not.
    // Use the EXT entry point: epoxy aborts on EGL 1.5's eglGetPlatformDisplay before a display
    // exists.
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) {
      Fail(ErrorKind::kResource, "headless OpenGL context",
           "EGL_MESA_platform_surfaceless is not offered by this EGL (needs Mesa's libEGL)");
    }
    display_ = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY) FailEgl("eglGetPlatformDisplayEXT(SURFACELESS_MESA)");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display_, &major, &minor)) FailEgl("eglInitialize");
    if (!eglBindAPI(EGL_OPENGL_API)) FailEgl("eglBindAPI(EGL_OPENGL_API)");
    // The default EGL_SURFACE_TYPE is EGL_WINDOW_BIT, which surfaceless displays never offer.
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                        EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!eglChooseConfig(display_, config_attributes, &config, 1, &count) || count < 1) {
      FailEgl("eglChooseConfig(OpenGL)");
    }
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3,
                                         EGL_CONTEXT_MINOR_VERSION, 3,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, context_attributes);
    if (context_ == EGL_NO_CONTEXT) FailEgl("eglCreateContext(OpenGL 3.3 core)");
    MakeCurrent();
  }

  ~HeadlessContext() override {
    if (display_ != EGL_NO_DISPLAY) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
      // Not eglTerminate: the display is shared process-wide and other contexts may live on it.
    }
  }

  void MakeCurrent() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      FailEgl("eglMakeCurrent(surfaceless)");
    }
  }

  void ReleaseCurrent() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

std::string GlContext::Describe() const {
  const auto text = [](GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return std::string(s ? s : "?");
  };
  return text(GL_RENDERER) + ", OpenGL " + text(GL_VERSION);
}

std::unique_ptr<GlContext> CreateHeadlessContext() { return std::make_unique<HeadlessContext>(); }

bool DisplayAvailable() {
  const char* x = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x != nullptr && *x != '\0') || (wayland != nullptr && *wayland != '\0');
}

WindowContext::WindowContext(int width, int height, const std::string& title) {
  if (!DisplayAvailable()) {
    Fail(ErrorKind::kResource, "window", "no display (DISPLAY is not set); use a headless command");
  }
  if (!glfwInit()) Fail(ErrorKind::kResource, "window", "glfwInit failed (no usable display?)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (window_ == nullptr) {
    glfwTerminate();
    Fail(ErrorKind::kResource, "window", "glfwCreateWindow failed for OpenGL 3.3 core");
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(1);
}

WindowContext::~WindowContext() {
  if (window_ != nullptr) glfwDestroyWindow(window_);
  glfwTerminate();
}

void WindowContext::MakeCurrent() { glfwMakeContextCurrent(window_); }
void WindowContext::ReleaseCurrent() { glfwMakeContextCurrent(nullptr); }
bool WindowContext::ShouldClose() const { return glfwWindowShouldClose(window_) != 0; }
void WindowContext::SwapBuffers() { glfwSwapBuffers(window_); }

}  // namespace eta::sim
