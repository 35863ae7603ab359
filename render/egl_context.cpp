// Headless OpenGL through Mesa's surfaceless EGL platform: needs no display
// and no environment variables; rendering goes into an FBO.
#include <epoxy/egl.h>

#include "render/gl_context.h"

namespace facet::render {

namespace {

class EglContext : public GlContext {
 public:
  EglContext() {
    if (!epoxy_has_egl())
      throw RenderUnavailable("EGL is not available (install libegl1 and libegl-mesa0)");
    const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const std::string ext = client_ext ? client_ext : "";
    if (ext.find("EGL_MESA_platform_surfaceless") != std::string::npos)
      display_ = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY)
      throw RenderUnavailable("EGL has no surfaceless platform (Mesa's libegl-mesa0 is needed)");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display_, &major, &minor))
      throw RenderUnavailable("eglInitialize failed (error 0x" + hex(eglGetError()) + ")");
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RED_SIZE, 8,
                                     EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                                     EGL_DEPTH_SIZE, 24, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                     EGL_NONE};
    EGLConfig config;
    EGLint count = 0;
    if (!eglChooseConfig(display_, config_attribs, &config, 1, &count) || count < 1) {
      eglTerminate(display_);
      throw RenderUnavailable("no EGL config with RGBA8 + depth 24 for desktop OpenGL");
    }
    eglBindAPI(EGL_OPENGL_API);
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, ctx_attribs);
    if (context_ == EGL_NO_CONTEXT) {
      eglTerminate(display_);
      throw RenderUnavailable("eglCreateContext for OpenGL 3.3 core failed (error 0x" +
                              hex(eglGetError()) + ")");
    }
    makeCurrent();
  }
  ~EglContext() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
  std::string backend() const override { return "egl"; }
  void makeCurrent() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw RenderUnavailable("eglMakeCurrent failed (error 0x" + hex(eglGetError()) + ")");
  }

 private:
  static std::string hex(EGLint v) {
    char b[16];
    std::snprintf(b, sizeof b, "%x", unsigned(v));
    return b;
  }
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<GlContext> createEglContext(const ContextOptions&) {
  return std::make_unique<EglContext>();
}

}  // namespace facet::render
