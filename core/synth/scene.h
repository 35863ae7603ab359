// The synthetic indoor world of `facet synth`: triangles grouped into planar
// surfaces, each surface with a material. Everything here is exact and
// deterministic, so the generated RGB-D frames carry exact ground truth.
//
// World frame: metres, z up (gravity is -z), x east, y north.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace facet::synth {

enum class Pattern : uint8_t {
  kPlain,     // base colour only (with a faint low-frequency variation)
  kStripes,   // wallpaper stripes
  kChecks,    // floor tiles
  kWood,      // wood grain
  kFabric,    // woven fabric
  kNoise,     // plaster / concrete
  kPicture,   // a framed picture / poster made of colour blocks
};

struct Material {
  Eigen::Vector3f base_rgb{0.7f, 0.7f, 0.7f};    // linear reflectance 0..1
  Eigen::Vector3f second_rgb{0.5f, 0.5f, 0.5f};  // the pattern's other colour
  Pattern pattern = Pattern::kPlain;
  float scale_m = 0.2f;  // pattern period
  uint32_t seed = 0;     // varies the procedural pattern
  std::string name;
};

// A planar surface: one ground-truth plane label. Its triangles all lie in
// the plane n . p = d (world frame, unit normal pointing to the visible side).
struct Surface {
  Eigen::Vector3f normal_world;
  float offset_m;  // d
  // In-plane axes for texture coordinates (orthonormal, perpendicular to n).
  Eigen::Vector3f tangent_u, tangent_v;
  int material = 0;
  int object = -1;   // the object (wall, table, chair...) it belongs to
  bool dynamic = false;  // belongs to a dynamic object (query-only clutter)
};

struct Triangle {
  Eigen::Vector3f a, b, c;
  int surface;
};

struct Light {
  enum Kind : uint8_t { kPoint, kDirectional } kind = kPoint;
  Eigen::Vector3f position_or_direction{0, 0, 2.5f};  // position (point) or direction towards the light
  Eigen::Vector3f rgb{1, 1, 1};  // intensity per channel
  float range_m = 8.f;           // point light falloff distance
  bool on = true;
  // Point lights light only points inside this box (their room): walls
  // would shadow them elsewhere anyway, and this saves the shadow rays.
  Eigen::Vector3f region_lo = Eigen::Vector3f::Constant(-1e9f), region_hi = Eigen::Vector3f::Constant(1e9f);
};

struct Scene {
  std::vector<Material> materials;
  std::vector<Surface> surfaces;
  std::vector<Triangle> triangles;
  std::vector<Light> lights;
  Eigen::Vector3f ambient_rgb{0.25f, 0.25f, 0.25f};
  std::vector<std::string> object_names;

  // Adds a planar convex polygon (vertices in order, counter-clockwise seen
  // from the side the normal points to) as one new surface; returns its id.
  int addPolygon(const std::vector<Eigen::Vector3f>& vertices, int material, int object,
                 bool dynamic = false);
  // An oriented box: centre, yaw about z, half extents; six surfaces, outward.
  // `skip_bottom` leaves out the face on the floor (never seen).
  void addBox(const Eigen::Vector3f& center, float yaw_rad, const Eigen::Vector3f& half_extents_m,
              int material, int object, bool skip_bottom = true, bool dynamic = false);
  int addMaterial(const Material& m);
  int addObject(const std::string& name);
};

}  // namespace facet::synth
