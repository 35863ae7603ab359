#include "render/snapshot.h"

#include <cmath>

#include "render/gl.h"
#include "render/offscreen_target.h"

namespace facet::render {

OrbitView defaultFrameView(const SceneGeometry& geometry, const Eigen::Isometry3d& T_world_camera,
                           float yaw_deg, float pitch_deg, float distance_scale) {
  Eigen::Vector3f center;
  float radius;
  geometry.bounds(&center, &radius);
  const Eigen::Isometry3f T = T_world_camera.cast<float>();
  OrbitView view;
  view.target = center;
  view.up = -T.linear().col(1);  // camera y points down
  // Front: from the scene back towards the sensor, so yaw 0 looks over its shoulder.
  Eigen::Vector3f front = T.translation() - center;
  if (front.norm() < 1e-3f) front = -T.linear().col(2);
  view.front = front.normalized();
  view.yaw_rad = yaw_deg * float(M_PI / 180.0);
  view.pitch_rad = pitch_deg * float(M_PI / 180.0);
  // Far enough for the points (radius) and the sensor (its distance) to fit.
  view.distance_m = distance_scale * 1.15f * std::max(radius / std::tan(0.45f), (T.translation() - center).norm() + radius * 0.6f);
  return view;
}

cv::Mat renderOffscreen(const SceneGeometry& geometry, const ViewCamera& camera, int width,
                        int height, const DrawStyle& style) {
  OffscreenTarget target(width, height);
  SceneRenderer renderer;
  renderer.upload(geometry);
  target.bind();
  renderer.draw(camera, width, height, style);
  glFinish();
  return target.readBgr();
}

}  // namespace facet::render
