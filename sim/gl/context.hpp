#pragma once
// OpenGL 3.3+ core contexts behind one interface: EGL with no display (headless tests, the loop's
// worker thread) or a GLFW window (the GUI). Functions are resolved through libepoxy.
#include <memory>
#include <string>

struct GLFWwindow;

namespace eta::sim {

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Binds the context to the calling thread. A context is current on at most one thread.
  virtual void MakeCurrent() = 0;
  virtual void ReleaseCurrent() = 0;
  // "EGL surfaceless: llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 core" etc. Requires current.
  std::string Describe() const;
};

// A headless context on Mesa's surfaceless platform (eglGetPlatformDisplayEXT with
// EGL_PLATFORM_SURFACELESS_MESA): needs no X server. Renders into framebuffer objects only.
// Throws eta::Error(kResource) naming the EGL call that failed when no context is available.
std::unique_ptr<GlContext> CreateHeadlessContext();

// A visible window with its own context (needs DISPLAY). Throws eta::Error(kResource) otherwise.
class WindowContext : public GlContext {
 public:
  WindowContext(int width, int height, const std::string& title);
  ~WindowContext() override;
  WindowContext(const WindowContext&) = delete;
  WindowContext& operator=(const WindowContext&) = delete;

  void MakeCurrent() override;
  void ReleaseCurrent() override;
  GLFWwindow* window() const { return window_; }
  bool ShouldClose() const;
  void SwapBuffers();

 private:
  GLFWwindow* window_ = nullptr;
};

// True when a window can probably be opened (DISPLAY or WAYLAND_DISPLAY set).
bool DisplayAvailable();

}  // namespace eta::sim
