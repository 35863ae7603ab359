// CPU-side geometry for the renderer: coloured points, line segments and
// triangles (alpha < 255: translucent). Built from core types; no GL here,
// so it is testable without a context.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"
#include "core/point_cloud.h"

namespace facet::render {

struct ColoredVertex {
  float x, y, z;       // world frame, metres
  uint8_t r, g, b, a;  // sRGB
};

struct SceneGeometry {
  std::vector<ColoredVertex> points;
  std::vector<ColoredVertex> lines;  // consecutive pairs are segments
  // Consecutive triples are triangles; a triangle's alpha is its first
  // vertex's (the renderer draws those below 255 blended, after the rest).
  std::vector<ColoredVertex> triangles;

  void clear() { points.clear(), lines.clear(), triangles.clear(); }
  // Robust centre (per-axis median) and radius (90th percentile distance)
  // of the points, or of the triangles' vertices when there are no points;
  // used to frame a default view.
  void bounds(Eigen::Vector3f* center, float* radius) const;
};

// Appends the valid points of `cloud`, every `stride`-th pixel in u and v,
// coloured from `color_on_depth` (CV_8UC3 BGR on the depth grid; grey when
// empty), moved into the world by T_world_camera.
void appendCloud(const OrganizedCloud& cloud, const cv::Mat& color_on_depth,
                 const Eigen::Isometry3d& T_world_camera, int stride, SceneGeometry* out);

// The depth camera's viewing frustum as 8 segments, apex at the camera
// centre, far rectangle at `depth_m` along the optical axis.
void appendFrustum(const PinholeIntrinsics& K, const Eigen::Isometry3d& T_world_camera,
                   float depth_m, const cv::Vec3b& rgb, SceneGeometry* out);

// Camera axes: x red, y green, z blue, each `length_m` long.
void appendAxes(const Eigen::Isometry3d& T_world_frame, float length_m, SceneGeometry* out);

}  // namespace facet::render
