#include "render/view_camera.h"

#include <algorithm>
#include <cmath>

namespace facet::render {

Eigen::Matrix4f ViewCamera::viewMatrix() const { return T_world_view.inverse().matrix(); }

Eigen::Matrix4f ViewCamera::projectionMatrix(float aspect) const {
  const float f = 1.f / std::tan(fov_y_rad / 2.f);
  Eigen::Matrix4f P = Eigen::Matrix4f::Zero();
  P(0, 0) = f / aspect;
  P(1, 1) = f;
  P(2, 2) = (far_m + near_m) / (near_m - far_m);
  P(2, 3) = 2.f * far_m * near_m / (near_m - far_m);
  P(3, 2) = -1.f;
  return P;
}

ViewCamera ViewCamera::lookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                              const Eigen::Vector3f& up) {
  const Eigen::Vector3f back = (eye - target).normalized();  // view +z
  Eigen::Vector3f right = up.cross(back);
  if (right.norm() < 1e-6f) right = Eigen::Vector3f::UnitX();  // looking along `up`
  right.normalize();
  const Eigen::Vector3f true_up = back.cross(right);
  ViewCamera c;
  c.T_world_view.linear().col(0) = right;
  c.T_world_view.linear().col(1) = true_up;
  c.T_world_view.linear().col(2) = back;
  c.T_world_view.translation() = eye;
  return c;
}

Eigen::Vector3f OrbitView::eye() const {
  const Eigen::Vector3f u = up.normalized();
  // Front projected into the plane perpendicular to up.
  Eigen::Vector3f f = front - front.dot(u) * u;
  if (f.norm() < 1e-6f) f = u.unitOrthogonal();
  f.normalize();
  const float pitch = std::clamp(pitch_rad, -1.55f, 1.55f);
  const Eigen::Vector3f dir =
      Eigen::AngleAxisf(yaw_rad, u) * (std::cos(pitch) * f + std::sin(pitch) * u);
  return target + distance_m * dir;
}

ViewCamera OrbitView::camera(float fov_y_rad) const {
  ViewCamera c = ViewCamera::lookAt(eye(), target, up);
  c.fov_y_rad = fov_y_rad;
  c.near_m = std::max(0.01f, distance_m * 0.01f);
  c.far_m = std::max(50.f, distance_m * 20.f);
  return c;
}

}  // namespace facet::render
