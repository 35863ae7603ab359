#include "render/gl_context.h"

#include "render/gl.h"

namespace facet::render {

std::string GlContext::describe() const {
  auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return str(GL_VERSION) + " / " + str(GL_RENDERER);
}

const std::vector<std::string>& glBackends() {
  static const std::vector<std::string> k = {"egl", "window"};
  return k;
}

std::unique_ptr<GlContext> createGlContext(const std::string& backend, const ContextOptions& options) {
  if (backend == "egl") return createEglContext(options);
  if (backend == "window") return createWindowContext(options);
  std::string valid;
  for (const auto& b : glBackends()) valid += (valid.empty() ? "" : ", ") + b;
  throw std::invalid_argument("unknown render backend '" + backend + "'; valid: " + valid);
}

}  // namespace facet::render
