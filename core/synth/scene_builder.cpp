// buildScene(): a BuildingPlan as triangles. Walls are pairs of half-thickness
// boxes (each side its own material) split around their openings, so door
// and window reveals come out as real planar surfaces.
#include <cmath>

#include "core/synth/building.h"

namespace facet::synth {

namespace {

constexpr float kFloorOverlap = 0.06f;  // floors run under the walls' inner half

struct ItemBuilder {
  Scene& scene;
  const Item& item;
  int object;
  // A box in the item's frame: centre (x, y, z above the item's base), size.
  void box(float x, float y, float z, float sx, float sy, float sz, int material) {
    const float c = std::cos(item.yaw_rad), s = std::sin(item.yaw_rad);
    const Eigen::Vector3f centre(item.position.x() + c * x - s * y, item.position.y() + s * x + c * y, item.position.z() + z);
    scene.addBox(centre, item.yaw_rad, {0.5f * sx, 0.5f * sy, 0.5f * sz}, material, object, true, item.dynamic);
  }
};

void addItem(Scene& scene, const Item& it) {
  static const char* kNames[] = {"table", "chair", "shelf", "cabinet", "sofa", "monitor", "column", "picture", "person", "box"};
  const int object = scene.addObject(kNames[int(it.kind)]);
  ItemBuilder b{scene, it, object};
  const float W = it.size_m.x(), D = it.size_m.y(), H = it.size_m.z();
  const int m = it.material, m2 = it.material2;
  switch (it.kind) {
    case ItemKind::kTable: {
      b.box(0, 0, H - 0.02f, W, D, 0.04f, m);
      const float lx = 0.5f * W - 0.06f, ly = 0.5f * D - 0.06f;
      for (int k = 0; k < 4; ++k) b.box(k & 1 ? lx : -lx, k & 2 ? ly : -ly, 0.5f * (H - 0.04f), 0.05f, 0.05f, H - 0.04f, m2);
      break;
    }
    case ItemKind::kChair: {
      const float seat = 0.46f;
      b.box(0, 0, seat - 0.025f, W, D, 0.05f, m);
      const float lx = 0.5f * W - 0.04f, ly = 0.5f * D - 0.04f;
      for (int k = 0; k < 4; ++k) b.box(k & 1 ? lx : -lx, k & 2 ? ly : -ly, 0.5f * (seat - 0.05f), 0.035f, 0.035f, seat - 0.05f, m2);
      b.box(0, -0.5f * D + 0.03f, 0.5f * (seat + H), W, 0.05f, H - seat, m);
      break;
    }
    case ItemKind::kShelf: {
      b.box(-0.5f * W + 0.01f, 0, 0.5f * H, 0.02f, D, H, m);
      b.box(0.5f * W - 0.01f, 0, 0.5f * H, 0.02f, D, H, m);
      b.box(0, -0.5f * D + 0.005f, 0.5f * H, W - 0.04f, 0.01f, H, m2);
      const int boards = std::max(2, int(H / 0.38f));
      for (int k = 0; k <= boards; ++k)
        b.box(0, 0.005f, std::min(H - 0.01f, 0.06f + k * (H - 0.07f) / boards), W - 0.04f, D - 0.01f, 0.02f, m);
      break;
    }
    case ItemKind::kCabinet: {
      b.box(0, 0, 0.5f * H, W, D, H, m);
      // Handles: small boxes on the front (+y), at the top for low cabinets.
      const float hz = H > 1.2f ? 0.5f * H : H - 0.1f;
      b.box(-0.15f * W, 0.5f * D + 0.012f, hz, 0.12f, 0.025f, 0.02f, m2);
      if (W > 0.7f) b.box(0.15f * W, 0.5f * D + 0.012f, hz, 0.12f, 0.025f, 0.02f, m2);
      break;
    }
    case ItemKind::kSofa: {
      b.box(0, 0.05f, 0.21f, W - 0.3f, D - 0.1f, 0.42f, m);                       // seat block
      b.box(0, -0.5f * D + 0.1f, 0.5f * H, W, 0.2f, H, m);                        // back
      b.box(-0.5f * W + 0.09f, 0.05f, 0.3f, 0.18f, D - 0.1f, 0.6f, m);             // arms
      b.box(0.5f * W - 0.09f, 0.05f, 0.3f, 0.18f, D - 0.1f, 0.6f, m);
      break;
    }
    case ItemKind::kMonitor: {
      b.box(0, 0, 0.01f, 0.25f, 0.16f, 0.02f, m);
      b.box(0, -0.02f, 0.08f, 0.05f, 0.03f, 0.12f, m);
      b.box(0, 0, 0.14f + 0.5f * (H - 0.14f), W, 0.035f, H - 0.14f, m);
      b.box(0, 0.019f, 0.14f + 0.5f * (H - 0.14f), W - 0.04f, 0.004f, H - 0.18f, m2);  // the screen
      break;
    }
    case ItemKind::kColumn:
    case ItemKind::kBox: b.box(0, 0, 0.5f * H, W, D, H, m); break;
    case ItemKind::kPicture: b.box(0, 0, 0.5f * H, W, D, H, m); break;
    case ItemKind::kPerson: {
      const float legs = 0.47f * H, torso = 0.36f * H, head = H - legs - torso;
      b.box(0, 0, 0.5f * legs, 0.34f, 0.22f, legs, m);
      b.box(0, 0, legs + 0.5f * torso, W, D, torso, m);
      b.box(0, 0, legs + torso + 0.5f * head, 0.2f, 0.22f, head, m2);
      break;
    }
  }
}

void addWall(Scene& scene, const BuildingPlan& plan, const Wall& w) {
  const Eigen::Vector2f d2 = (w.end - w.start).normalized();
  const float len = (w.end - w.start).norm();
  const Eigen::Vector2f left(-d2.y(), d2.x());
  const float yaw = std::atan2(d2.y(), d2.x());
  const int object = scene.addObject("wall");
  // One piece of the wall between along a..b and heights z0..z1, both halves.
  auto piece = [&](float a, float b, float z0, float z1) {
    if (b - a < 1e-4f || z1 - z0 < 1e-4f) return;
    for (int side = 0; side < 2; ++side) {
      const float off = (side == 0 ? 0.25f : -0.25f) * w.thickness_m;
      const Eigen::Vector2f c = w.start + d2 * (0.5f * (a + b)) + left * off;
      scene.addBox({c.x(), c.y(), 0.5f * (z0 + z1)}, yaw, {0.5f * (b - a), 0.25f * w.thickness_m, 0.5f * (z1 - z0)},
                   side == 0 ? w.material_left : w.material_right, object, true);
    }
  };
  float at = 0;
  for (const Opening& o : w.openings) {
    piece(at, o.from_m, 0, w.height_m);
    piece(o.from_m, o.to_m, 0, o.bottom_m);
    piece(o.from_m, o.to_m, o.top_m, w.height_m);
    at = o.to_m;
    const Eigen::Vector2f a2 = w.start + d2 * o.from_m, b2 = w.start + d2 * o.to_m;
    if (o.window) {
      // The pane sits in the middle of the wall: a recess on both sides.
      const Eigen::Vector2f c = 0.5f * (a2 + b2);
      scene.addBox({c.x(), c.y(), 0.5f * (o.bottom_m + o.top_m)}, yaw, {0.5f * (o.to_m - o.from_m), 0.01f, 0.5f * (o.top_m - o.bottom_m)},
                   plan.glass_material, scene.addObject("window"), true);
      continue;
    }
    // Door frame: two jambs and a head, standing 2 cm proud of both faces.
    const int frame = scene.addObject("door frame");
    const float ft = 0.5f * w.thickness_m + 0.02f, fw = 0.06f;
    for (const Eigen::Vector2f& p : {Eigen::Vector2f(a2 - d2 * (0.5f * fw)), Eigen::Vector2f(b2 + d2 * (0.5f * fw))})
      scene.addBox({p.x(), p.y(), 0.5f * (o.top_m + fw)}, yaw, {0.5f * fw, ft, 0.5f * (o.top_m + fw)}, plan.frame_material, frame, true);
    const Eigen::Vector2f hc = 0.5f * (a2 + b2);
    scene.addBox({hc.x(), hc.y(), o.top_m + 0.5f * fw}, yaw, {0.5f * (o.to_m - o.from_m), ft, 0.5f * fw}, plan.frame_material, frame, true);
    // Door leaf hinged at the opening's start, swung towards the room side.
    const float width = o.to_m - o.from_m - 0.01f;
    const Eigen::Vector2f side = o.swing_left ? left : Eigen::Vector2f(-left);
    const Eigen::Vector2f hinge = a2 + side * (0.5f * w.thickness_m);
    const Eigen::Vector2f dir = std::cos(o.door_angle_rad) * d2 + std::sin(o.door_angle_rad) * side;
    const Eigen::Vector2f perp(-dir.y(), dir.x());
    const Eigen::Vector2f c = hinge + dir * (0.5f * width) + perp * 0.021f;
    scene.addBox({c.x(), c.y(), 0.5f * (o.top_m - 0.01f)}, std::atan2(dir.y(), dir.x()), {0.5f * width, 0.02f, 0.5f * (o.top_m - 0.01f)},
                 plan.door_material, scene.addObject("door"), true, true);
  }
  piece(at, len, 0, w.height_m);
}

}  // namespace

Scene buildScene(const BuildingPlan& plan) {
  Scene scene;
  scene.materials = plan.materials;
  scene.ambient_rgb = plan.ambient_rgb;
  for (const Room& r : plan.rooms) {
    const Eigen::Vector2f lo = r.lo - Eigen::Vector2f::Constant(kFloorOverlap), hi = r.hi + Eigen::Vector2f::Constant(kFloorOverlap);
    const int floor = scene.addObject(std::string(roomKindName(r.kind)) + " floor");
    scene.addPolygon({{lo.x(), lo.y(), 0}, {hi.x(), lo.y(), 0}, {hi.x(), hi.y(), 0}, {lo.x(), hi.y(), 0}}, r.floor_material, floor);
    const int ceiling = scene.addObject(std::string(roomKindName(r.kind)) + " ceiling");
    const float h = plan.height_m;
    scene.addPolygon({{lo.x(), lo.y(), h}, {lo.x(), hi.y(), h}, {hi.x(), hi.y(), h}, {hi.x(), lo.y(), h}}, r.ceiling_material, ceiling);
  }
  for (const Wall& w : plan.walls) addWall(scene, plan, w);
  for (const Item& it : plan.items) addItem(scene, it);
  for (const LightSpec& L : plan.lights) scene.lights.push_back(L.light);
  return scene;
}

}  // namespace facet::synth
