#include "render/scene_renderer.h"

#include <stdexcept>
#include <string>

#include "render/gl.h"

namespace facet::render {

namespace {

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 color;
uniform mat4 mvp;
uniform float point_size;
out vec4 v_color;
void main() {
  gl_Position = mvp * vec4(position, 1.0);
  gl_PointSize = point_size;
  v_color = color;
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec4 v_color;
out vec4 frag_color;
void main() { frag_color = v_color; }
)";

unsigned compile(GLenum type, const char* source) {
  const unsigned s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw std::runtime_error(std::string("shader compile failed: ") + log);
  }
  return s;
}

}  // namespace

SceneRenderer::SceneRenderer() {
  const unsigned vs = compile(GL_VERTEX_SHADER, kVertexShader);
  const unsigned fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(program_, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader link failed: ") + log);
  }
  loc_mvp_ = glGetUniformLocation(program_, "mvp");
  loc_point_size_ = glGetUniformLocation(program_, "point_size");
  glGenVertexArrays(3, vao_);
  glGenBuffers(3, vbo_);
  for (int i = 0; i < 3; ++i) {
    glBindVertexArray(vao_[i]);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_[i]);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(ColoredVertex), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(ColoredVertex),
                          reinterpret_cast<void*>(offsetof(ColoredVertex, r)));
  }
  glBindVertexArray(0);
}

SceneRenderer::~SceneRenderer() {
  glDeleteBuffers(3, vbo_);
  glDeleteVertexArrays(3, vao_);
  glDeleteProgram(program_);
}

void SceneRenderer::upload(const SceneGeometry& g) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo_[0]);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(g.points.size() * sizeof(ColoredVertex)), g.points.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_[1]);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(g.lines.size() * sizeof(ColoredVertex)), g.lines.data(), GL_STATIC_DRAW);
  // Opaque triangles first, translucent ones after, so each is one draw call.
  const size_t n = g.triangles.size() / 3 * 3;
  staging_.clear();
  staging_.reserve(n);
  for (int pass = 0; pass < 2; ++pass)
    for (size_t i = 0; i < n; i += 3)
      if ((g.triangles[i].a == 255) == (pass == 0)) staging_.insert(staging_.end(), &g.triangles[i], &g.triangles[i] + 3);
  size_t opaque = 0;
  while (opaque < staging_.size() && staging_[opaque].a == 255) opaque += 3;
  glBindBuffer(GL_ARRAY_BUFFER, vbo_[2]);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(staging_.size() * sizeof(ColoredVertex)), staging_.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  point_count_ = g.points.size();
  line_count_ = g.lines.size();
  opaque_vertices_ = opaque;
  translucent_vertices_ = staging_.size() - opaque;
}

void SceneRenderer::draw(const ViewCamera& camera, int w, int h, const DrawStyle& style) {
  if (style.clear) {
    glClearColor(style.background_rgb.x(), style.background_rgb.y(), style.background_rgb.z(), 1.f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  // 1 px points skip llvmpipe's wide-point stage (a quad per point).
  if (style.point_size_px > 1.f)
    glEnable(GL_PROGRAM_POINT_SIZE);
  else
    glDisable(GL_PROGRAM_POINT_SIZE), glPointSize(1.f);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  const Eigen::Matrix4f mvp = camera.projectionMatrix(float(w) / float(std::max(1, h))) * camera.viewMatrix();
  glUseProgram(program_);
  glUniformMatrix4fv(loc_mvp_, 1, GL_FALSE, mvp.data());  // Eigen is column-major like GL
  glUniform1f(loc_point_size_, style.point_size_px);
  if (opaque_vertices_ > 0) {
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.f, 1.f);
    glBindVertexArray(vao_[2]);
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(opaque_vertices_));
    glDisable(GL_POLYGON_OFFSET_FILL);
  }
  glBindVertexArray(vao_[0]);
  glDrawArrays(GL_POINTS, 0, GLsizei(point_count_));
  glBindVertexArray(vao_[1]);
  glDrawArrays(GL_LINES, 0, GLsizei(line_count_));
  if (translucent_vertices_ > 0) {
    // Unsorted: translucent features are few and only need to read as "faded".
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glBindVertexArray(vao_[2]);
    glDrawArrays(GL_TRIANGLES, GLint(opaque_vertices_), GLsizei(translucent_vertices_));
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glBindVertexArray(0);
  glUseProgram(0);
  glDisable(GL_DEPTH_TEST);
}

}  // namespace facet::render
