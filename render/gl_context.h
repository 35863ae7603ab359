// The GPU boundary: an OpenGL 3.3 core context from a backend chosen by name.
//   egl     Mesa surfaceless EGL: no display, no window; draw into an
//           OffscreenTarget. For the CLI, tests and CI.
//   window  a GLFW window (needs an X display; Xvfb works).
// createGlContext() is the only place that knows the backends; a wrong name
// lists the valid ones.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

struct GLFWwindow;

namespace facet::render {

// The backend cannot start here (no EGL, no display, ...). The CLI maps it to
// exit code kExitUnavailable and GL tests to a skip.
class RenderUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ContextOptions {
  int width = 1280;   // window size in screen pixels (window backend)
  int height = 800;
  std::string title = "Facet";
  bool visible = true;  // window backend: false creates a hidden window
  bool vsync = true;
};

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual std::string backend() const = 0;
  virtual void makeCurrent() = 0;
  // The GLFW window, or nullptr for headless backends.
  virtual GLFWwindow* window() { return nullptr; }
  // "4.5 (Core Profile) Mesa 22.3.6 / llvmpipe (...)"
  std::string describe() const;
};

const std::vector<std::string>& glBackends();
// Throws std::invalid_argument for an unknown name, RenderUnavailable when
// the backend exists but cannot start on this machine.
std::unique_ptr<GlContext> createGlContext(const std::string& backend,
                                           const ContextOptions& options = {});

// Per-backend factories (one file each).
std::unique_ptr<GlContext> createEglContext(const ContextOptions& options);
std::unique_ptr<GlContext> createWindowContext(const ContextOptions& options);

}  // namespace facet::render
