// An interactive window through GLFW (X11). GLFW cannot start without a
// display, so headless code uses the egl backend instead.
#include "render/gl.h"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <mutex>

#include "render/gl_context.h"

namespace facet::render {

namespace {

std::string g_last_glfw_error;
void onGlfwError(int, const char* message) { g_last_glfw_error = message ? message : "?"; }

class WindowContext : public GlContext {
 public:
  explicit WindowContext(const ContextOptions& o) {
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit())
      throw RenderUnavailable("cannot open a window: " + g_last_glfw_error +
                              " (run under a desktop session or xvfb-run, or use --backend egl)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, o.visible ? GLFW_TRUE : GLFW_FALSE);
    window_ = glfwCreateWindow(o.width, o.height, o.title.c_str(), nullptr, nullptr);
    if (!window_) {
      glfwTerminate();
      throw RenderUnavailable("glfwCreateWindow failed: " + g_last_glfw_error);
    }
    makeCurrent();
    glfwSwapInterval(o.vsync ? 1 : 0);
  }
  ~WindowContext() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  std::string backend() const override { return "window"; }
  void makeCurrent() override { glfwMakeContextCurrent(window_); }
  GLFWwindow* window() override { return window_; }

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace

std::unique_ptr<GlContext> createWindowContext(const ContextOptions& o) {
  return std::make_unique<WindowContext>(o);
}

}  // namespace facet::render
