// The small synthetic map of gltf_export_test: three local models with
// outlined and outline-less surfaces, an ignored and a labelled surface,
// lines of every type (one ignored), tags, notes and several source images.
#pragma once
#include <Eigen/Geometry>
#include <cmath>

#include "core/features/lines.h"
#include "core/recognition/local_model.h"

namespace facet::gltf_test::synthetic {

using namespace recognition;

// A plane segment n . p = rho about `c`, S_F's x axis any perpendicular; a
// regular pentagon outline (plus one degenerate triangle the export drops)
// when `outline`, else only the extent.
inline ModelSurface surface(const Eigen::Vector3d& n, const Eigen::Vector3d& c, bool outline) {
  ModelSurface s;
  s.n = n.normalized();
  s.rho_m = s.n.dot(c);
  s.centroid_m = c;
  const Eigen::Vector3d x = s.n.unitOrthogonal(), y = s.n.cross(x);
  s.R_model_surface.col(0) = x, s.R_model_surface.col(1) = y, s.R_model_surface.col(2) = s.n;
  s.extent_m = Eigen::Vector4d(-0.4, 0.5, -0.3, 0.2);
  s.pixel_count = 1234;
  s.area_m2 = 0.45;
  if (outline) {
    for (int k = 0; k < 5; ++k) {
      const double a = 2 * M_PI * k / 5;
      s.outline_m.push_back((c + 0.3 * (std::cos(a) * x + std::sin(a) * y)).cast<float>());
    }
    s.outline_triangles = {0, 1, 2, 0, 2, 3, 0, 3, 4, 1, 1, 2};
  }
  return s;
}

inline ModelLine line(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, features::LineType type) {
  ModelLine l;
  l.p0_m = p0, l.p1_m = p1;
  l.length_m = (p1 - p0).norm();
  l.direction = (p1 - p0) / l.length_m;
  l.type = int(type);
  l.support_px = 50;
  return l;
}

inline Eigen::Isometry3d pose(double angle_deg, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle_deg * M_PI / 180, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

inline Map syntheticMap() {
  Map map;
  map.source = "synthetic test map";
  map.descriptor = "HSV16S";
  map.camera = PinholeIntrinsics{};
  LocalModel a;
  a.id = 10, a.name = "frame-000000";
  a.T_map_model = pose(30, {0.2, 1, 0.1}, {1, 2, 0.5});
  a.tags = {"kitchen", "north wall"};
  a.notes = "the first place";
  a.surfaces.push_back(surface({0, 0, -1}, {0, 0, 3}, true));        // wall ahead
  a.surfaces.push_back(surface({0, -1, 0}, {0, 1.2, 2}, false));     // floor, no outline (an old map)
  a.surfaces.push_back(surface({1, 0, 0}, {-1.5, 0, 2.5}, true));    // side wall, ignored
  a.surfaces.push_back(surface({0, -1, 0.2}, {0.5, 0.4, 2}, true));  // a labelled table top
  a.surfaces[1].mean_rgb = Eigen::Vector3f(0.8f, 0.4f, 0.2f);
  a.surfaces[2].ignored = true;
  a.surfaces[3].label = "table";
  a.lines.push_back(line({-1, 0, 3}, {1, 0, 3}, features::LineType::kOccluding));
  a.lines.push_back(line({-1.5, 1.2, 2}, {-1.5, 1.2, 3}, features::LineType::kIntersection));
  a.lines.push_back(line({0, -0.5, 3}, {0.5, -0.5, 3}, features::LineType::kColour));
  a.lines.push_back(line({0, 0.5, 3}, {0.5, 0.6, 3}, features::LineType::kOccluding));
  a.lines[3].ignored = true, a.lines[3].label = "moved chair";
  a.source_frames = {"frame-000000", "frame-000003"};
  a.T_model_source = {Eigen::Isometry3d::Identity(), pose(20, {0, 1, 0}, {0.01, 0, 0})};
  map.models.push_back(a);

  LocalModel b;
  b.id = 11, b.name = "frame-000057";
  b.T_map_model = pose(-50, {0, 1, 0.3}, {2.5, 1.8, -0.7});
  b.surfaces.push_back(surface({0.3, 0, -1}, {0.2, 0.1, 2.5}, true));
  b.surfaces.push_back(surface({0, -1, 0}, {0, 1.1, 1.8}, true));
  b.lines.push_back(line({-0.5, 1.1, 2}, {0.5, 1.1, 2.2}, features::LineType::kIntersection));
  b.source_frames = {"frame-000057"};
  b.T_model_source = {Eigen::Isometry3d::Identity()};
  map.models.push_back(b);

  LocalModel c;  // no lines, no sources recorded, no outline
  c.id = 13, c.name = "frame-000096";
  c.T_map_model = pose(95, {1, 0.2, 0}, {-1, 0.3, 2});
  c.surfaces.push_back(surface({0, 0, -1}, {0, 0, 2}, false));
  map.models.push_back(c);
  return map;
}

}  // namespace facet::gltf_test::synthetic
