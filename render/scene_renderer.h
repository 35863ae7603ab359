// Draws SceneGeometry (coloured points and line segments) with a ViewCamera
// into whatever framebuffer is bound. Needs a current GL 3.3 core context.
#pragma once

#include <Eigen/Core>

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

 private:
  unsigned program_ = 0;
  int loc_mvp_ = -1, loc_point_size_ = -1;
  unsigned vao_[2] = {0, 0}, vbo_[2] = {0, 0};
  size_t point_count_ = 0, line_count_ = 0;
};

}  // namespace facet::render
