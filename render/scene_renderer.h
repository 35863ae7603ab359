// Draws SceneGeometry (coloured points, line segments and triangles) with a
// ViewCamera into whatever framebuffer is bound. Needs a current GL 3.3 core
// context. Opaque triangles are drawn first (pushed back a little by a
// polygon offset so lines on their edges stay visible), then points and
// lines, then the translucent triangles blended without depth writes. The GL
// state it touches is put back to what the ImGui renderer expects (no depth
// test, no blending left on from here, depth writes on).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "render/scene_geometry.h"
#include "render/view_camera.h"

namespace facet::render {

struct DrawStyle {
  float point_size_px = 2.f;
  Eigen::Vector3f background_rgb = Eigen::Vector3f(0.11f, 0.12f, 0.14f);
  bool clear = true;
};

class SceneRenderer {
 public:
  SceneRenderer();  // compiles the shaders; throws std::runtime_error with the GLSL log
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Uploads the geometry (keep it unchanged between frames to skip this).
  void upload(const SceneGeometry& geometry);
  // Draws into the bound framebuffer's viewport of the given size.
  void draw(const ViewCamera& camera, int viewport_width, int viewport_height,
            const DrawStyle& style = {});
  size_t pointCount() const { return point_count_; }
  size_t lineVertexCount() const { return line_count_; }
  size_t triangleCount() const { return (opaque_vertices_ + translucent_vertices_) / 3; }
  size_t translucentTriangleCount() const { return translucent_vertices_ / 3; }

 private:
  unsigned program_ = 0;
  int loc_mvp_ = -1, loc_point_size_ = -1;
  // 0 points, 1 lines, 2 triangles (opaque ones first, then translucent).
  unsigned vao_[3] = {0, 0, 0}, vbo_[3] = {0, 0, 0};
  size_t point_count_ = 0, line_count_ = 0;
  size_t opaque_vertices_ = 0, translucent_vertices_ = 0;
  std::vector<ColoredVertex> staging_;  // reused by upload()
};

}  // namespace facet::render
