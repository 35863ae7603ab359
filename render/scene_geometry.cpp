#include "render/scene_geometry.h"

#include <algorithm>

namespace facet::render {

namespace {
ColoredVertex vertex(const Eigen::Vector3f& p, const cv::Vec3b& rgb) {
  return {p.x(), p.y(), p.z(), rgb[0], rgb[1], rgb[2], 255};
}
}  // namespace

void SceneGeometry::bounds(Eigen::Vector3f* center, float* radius) const {
  const std::vector<ColoredVertex>& points = this->points.empty() ? triangles : this->points;
  if (points.empty()) {
    *center = Eigen::Vector3f::Zero();
    *radius = 1.f;
    return;
  }
  // A subsample is enough for a view's framing.
  const size_t step = std::max<size_t>(1, points.size() / 20000);
  std::vector<float> c[3];
  for (size_t i = 0; i < points.size(); i += step) {
    c[0].push_back(points[i].x);
    c[1].push_back(points[i].y);
    c[2].push_back(points[i].z);
  }
  for (int k = 0; k < 3; ++k) {
    std::nth_element(c[k].begin(), c[k].begin() + c[k].size() / 2, c[k].end());
    (*center)[k] = c[k][c[k].size() / 2];
  }
  std::vector<float> d;
  for (size_t i = 0; i < points.size(); i += step)
    d.push_back((Eigen::Vector3f(points[i].x, points[i].y, points[i].z) - *center).norm());
  std::nth_element(d.begin(), d.begin() + d.size() * 9 / 10, d.end());
  *radius = std::max(0.1f, d[d.size() * 9 / 10]);
}

void appendCloud(const OrganizedCloud& cloud, const cv::Mat& color_on_depth,
                 const Eigen::Isometry3d& T_world_camera, int stride, SceneGeometry* out) {
  stride = std::max(1, stride);
  const bool has_color = !color_on_depth.empty() && color_on_depth.cols == cloud.width &&
                         color_on_depth.rows == cloud.height && color_on_depth.type() == CV_8UC3;
  const Eigen::Matrix3f R = T_world_camera.linear().cast<float>();
  const Eigen::Vector3f t = T_world_camera.translation().cast<float>();
  out->points.reserve(out->points.size() + size_t(cloud.valid_count / (stride * stride) + 16));
  for (int v = 0; v < cloud.height; v += stride)
    for (int u = 0; u < cloud.width; u += stride) {
      const float* p = cloud.at(u, v);
      if (!(p[2] == p[2])) continue;
      const Eigen::Vector3f q = R * Eigen::Vector3f(p[0], p[1], p[2]) + t;
      cv::Vec3b rgb(170, 170, 170);
      if (has_color) {
        const cv::Vec3b bgr = color_on_depth.at<cv::Vec3b>(v, u);
        rgb = cv::Vec3b(bgr[2], bgr[1], bgr[0]);
      }
      out->points.push_back(vertex(q, rgb));
    }
}

void appendFrustum(const PinholeIntrinsics& K, const Eigen::Isometry3d& T_world_camera,
                   float depth_m, const cv::Vec3b& rgb, SceneGeometry* out) {
  const Eigen::Isometry3f T = T_world_camera.cast<float>();
  auto corner = [&](double u, double v) {
    return T * Eigen::Vector3f(float((u - K.cx) / K.fx * depth_m), float((v - K.cy) / K.fy * depth_m), depth_m);
  };
  const Eigen::Vector3f apex = T.translation();
  const Eigen::Vector3f c[4] = {corner(-0.5, -0.5), corner(K.width - 0.5, -0.5),
                                corner(K.width - 0.5, K.height - 0.5), corner(-0.5, K.height - 0.5)};
  for (int i = 0; i < 4; ++i) {
    out->lines.push_back(vertex(apex, rgb));
    out->lines.push_back(vertex(c[i], rgb));
    out->lines.push_back(vertex(c[i], rgb));
    out->lines.push_back(vertex(c[(i + 1) % 4], rgb));
  }
}

void appendAxes(const Eigen::Isometry3d& T_world_frame, float length_m, SceneGeometry* out) {
  const Eigen::Isometry3f T = T_world_frame.cast<float>();
  const cv::Vec3b colors[3] = {{230, 60, 60}, {60, 200, 60}, {70, 110, 240}};
  for (int k = 0; k < 3; ++k) {
    out->lines.push_back(vertex(T.translation(), colors[k]));
    out->lines.push_back(vertex(T * (length_m * Eigen::Vector3f::Unit(k)), colors[k]));
  }
}

}  // namespace facet::render
