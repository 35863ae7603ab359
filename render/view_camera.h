// The virtual camera that looks at a scene (not the RGB-D sensor), and an
// orbit controller around a target point used by `facet render` and the
// studio's 3-D view.
#pragma once

#include <Eigen/Geometry>

namespace facet::render {

struct ViewCamera {
  // Pose of the view in the world; the view frame follows OpenGL: x right,
  // y up, looking down -z.
  Eigen::Isometry3f T_world_view = Eigen::Isometry3f::Identity();
  float fov_y_rad = 0.9f;  // ~52 degrees
  float near_m = 0.02f;
  float far_m = 200.f;

  Eigen::Matrix4f viewMatrix() const;  // world -> view
  Eigen::Matrix4f projectionMatrix(float aspect) const;
  static ViewCamera lookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                           const Eigen::Vector3f& up);
};

// Spherical coordinates around `target`: yaw about `up`, pitch above the
// plane perpendicular to `up`, measured from the `front` direction (the
// direction from the target towards the eye at yaw = pitch = 0).
struct OrbitView {
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
  Eigen::Vector3f up = Eigen::Vector3f::UnitY();
  Eigen::Vector3f front = Eigen::Vector3f::UnitZ();
  float yaw_rad = 0.f;
  float pitch_rad = 0.f;
  float distance_m = 3.f;

  Eigen::Vector3f eye() const;
  ViewCamera camera(float fov_y_rad = 0.9f) const;
};

}  // namespace facet::render
