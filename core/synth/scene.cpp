#include "core/synth/scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace facet::synth {

int Scene::addMaterial(const Material& m) {
  materials.push_back(m);
  return int(materials.size()) - 1;
}

int Scene::addObject(const std::string& name) {
  object_names.push_back(name);
  return int(object_names.size()) - 1;
}

int Scene::addPolygon(const std::vector<Eigen::Vector3f>& v, int material, int object, bool dynamic) {
  if (v.size() < 3) throw std::invalid_argument("a polygon needs at least 3 vertices");
  const Eigen::Vector3f n = (v[1] - v[0]).cross(v[2] - v[0]).normalized();
  Surface s;
  s.normal_world = n;
  s.offset_m = n.dot(v[0]);
  // Texture axes: horizontal surfaces use world x/y; others run along the
  // horizontal edge, so stripes on walls are vertical as in real rooms.
  if (std::fabs(n.z()) > 0.9f) {
    s.tangent_u = (Eigen::Vector3f::UnitX() - n * n.x()).normalized();
  } else {
    s.tangent_u = Eigen::Vector3f::UnitZ().cross(n).normalized();
  }
  s.tangent_v = n.cross(s.tangent_u);
  s.material = material;
  s.object = object;
  s.dynamic = dynamic;
  surfaces.push_back(s);
  const int id = int(surfaces.size()) - 1;
  for (size_t i = 1; i + 1 < v.size(); ++i) triangles.push_back({v[0], v[i], v[i + 1], id});
  return id;
}

void Scene::addBox(const Eigen::Vector3f& c, float yaw, const Eigen::Vector3f& h, int material, int object,
                   bool skip_bottom, bool dynamic) {
  const Eigen::Matrix3f R = Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  auto P = [&](float sx, float sy, float sz) {
    return Eigen::Vector3f(c + R * Eigen::Vector3f(sx * h.x(), sy * h.y(), sz * h.z()));
  };
  // Each face counter-clockwise seen from outside.
  addPolygon({P(-1, -1, 1), P(1, -1, 1), P(1, 1, 1), P(-1, 1, 1)}, material, object, dynamic);      // top
  if (!skip_bottom)
    addPolygon({P(-1, -1, -1), P(-1, 1, -1), P(1, 1, -1), P(1, -1, -1)}, material, object, dynamic);  // bottom
  addPolygon({P(1, -1, -1), P(1, 1, -1), P(1, 1, 1), P(1, -1, 1)}, material, object, dynamic);      // +x
  addPolygon({P(-1, 1, -1), P(-1, -1, -1), P(-1, -1, 1), P(-1, 1, 1)}, material, object, dynamic);  // -x
  addPolygon({P(1, 1, -1), P(-1, 1, -1), P(-1, 1, 1), P(1, 1, 1)}, material, object, dynamic);      // +y
  addPolygon({P(-1, -1, -1), P(1, -1, -1), P(1, -1, 1), P(-1, -1, 1)}, material, object, dynamic);  // -y
}

}  // namespace facet::synth
