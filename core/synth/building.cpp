// makeBuildingPlan(): the layout of rooms, walls, furniture, lights and
// viewpoints; applyVariant(): dynamic objects and lighting changes.
#include "core/synth/building.h"

#include <algorithm>
#include <cmath>

#include "core/synth/random.h"

namespace facet::synth {

const char* roomKindName(RoomKind k) {
  switch (k) {
    case RoomKind::kOffice: return "office";
    case RoomKind::kLiving: return "living room";
    case RoomKind::kMeeting: return "meeting room";
    case RoomKind::kKitchen: return "kitchen";
    case RoomKind::kCorridor: return "corridor";
  }
  return "?";
}

namespace {

constexpr float kInnerWall = 0.12f, kOuterWall = 0.30f, kDoorWidth = 0.9f, kDoorHeight = 2.1f;

Eigen::Vector3f rgb(float r, float g, float b) { return {r, g, b}; }

// Palettes: realistic, fairly desaturated interior colours (linear reflectance).
const Eigen::Vector3f kWallColors[] = {rgb(0.72f, 0.70f, 0.64f), rgb(0.62f, 0.66f, 0.70f), rgb(0.70f, 0.62f, 0.52f),
                                       rgb(0.55f, 0.62f, 0.52f), rgb(0.75f, 0.75f, 0.75f), rgb(0.66f, 0.52f, 0.50f),
                                       rgb(0.45f, 0.52f, 0.62f), rgb(0.78f, 0.72f, 0.56f)};
const Eigen::Vector3f kWoodColors[] = {rgb(0.45f, 0.28f, 0.14f), rgb(0.62f, 0.45f, 0.26f), rgb(0.30f, 0.18f, 0.10f),
                                       rgb(0.70f, 0.58f, 0.40f)};
const Eigen::Vector3f kFabricColors[] = {rgb(0.15f, 0.22f, 0.40f), rgb(0.45f, 0.12f, 0.10f), rgb(0.25f, 0.35f, 0.22f),
                                         rgb(0.35f, 0.33f, 0.30f), rgb(0.55f, 0.45f, 0.20f), rgb(0.12f, 0.12f, 0.13f)};
const Eigen::Vector3f kFloorColors[] = {rgb(0.50f, 0.48f, 0.45f), rgb(0.32f, 0.30f, 0.30f), rgb(0.60f, 0.55f, 0.48f),
                                        rgb(0.22f, 0.25f, 0.30f)};

template <size_t N>
const Eigen::Vector3f& pick(const Eigen::Vector3f (&a)[N], Rng& r) { return a[r.integer(0, int(N) - 1)]; }

int addMaterial(BuildingPlan& p, Pattern pattern, const Eigen::Vector3f& base, const Eigen::Vector3f& second,
                float scale, Rng& r, const std::string& name) {
  Material m;
  m.base_rgb = base, m.second_rgb = second, m.pattern = pattern, m.scale_m = scale;
  m.seed = uint32_t(r.next()), m.name = name;
  p.materials.push_back(m);
  return int(p.materials.size()) - 1;
}

int wallMaterial(BuildingPlan& p, Rng& r) {
  const Eigen::Vector3f base = pick(kWallColors, r);
  const double c = r.uniform();
  if (c < 0.5) return addMaterial(p, Pattern::kPlain, base, base, 1.f, r, "paint");
  if (c < 0.75) return addMaterial(p, Pattern::kStripes, base, base * 0.82f, float(r.uniform(0.08, 0.25)), r, "wallpaper");
  return addMaterial(p, Pattern::kNoise, base, base * 0.85f, float(r.uniform(0.3, 0.8)), r, "plaster");
}

int floorMaterial(BuildingPlan& p, Rng& r) {
  const double c = r.uniform();
  if (c < 0.4) return addMaterial(p, Pattern::kWood, pick(kWoodColors, r), pick(kWoodColors, r), float(r.uniform(0.15, 0.25)), r, "parquet");
  if (c < 0.7) {
    const Eigen::Vector3f a = pick(kFloorColors, r);
    return addMaterial(p, Pattern::kChecks, a, a * float(r.uniform(0.6, 0.9)), float(r.uniform(0.3, 0.6)), r, "tiles");
  }
  return addMaterial(p, Pattern::kFabric, pick(kFloorColors, r), pick(kFloorColors, r) * 0.8f, 0.5f, r, "carpet");
}

struct Footprint {
  Eigen::Vector2f lo, hi;
  bool overlaps(const Footprint& o, float margin) const {
    return lo.x() < o.hi.x() + margin && o.lo.x() < hi.x() + margin && lo.y() < o.hi.y() + margin &&
           o.lo.y() < hi.y() + margin;
  }
};

Footprint footprint(const Eigen::Vector3f& pos, float yaw, const Eigen::Vector3f& size) {
  const float c = std::fabs(std::cos(yaw)), s = std::fabs(std::sin(yaw));
  const Eigen::Vector2f half(0.5f * (c * size.x() + s * size.y()), 0.5f * (s * size.x() + c * size.y()));
  return {pos.head<2>() - half, pos.head<2>() + half};
}

// Places items of a room against its walls or in its middle without overlap.
class RoomFurnisher {
 public:
  RoomFurnisher(BuildingPlan& plan, const Room& room, Rng& rng, const Footprint& door_zone)
      : plan_(plan), room_(room), rng_(rng) {
    taken_.push_back(door_zone);
  }

  // Against a wall: side 0 = south (y lo), 1 = north, 2 = west, 3 = east. The
  // item's local +y (its front) faces into the room.
  bool againstWall(ItemKind kind, const Eigen::Vector3f& size, int material, int material2, int side = -1,
                   float z = 0.f, bool mark = true) {
    for (int attempt = 0; attempt < 24; ++attempt) {
      const int s = side >= 0 ? side : rng_.integer(0, 3);
      const float yaw = s == 0 ? 0.f : s == 1 ? float(M_PI) : s == 2 ? float(-M_PI / 2) : float(M_PI / 2);
      const Eigen::Vector2f lo = room_.lo, hi = room_.hi;
      const float along_len = (s < 2 ? hi.x() - lo.x() : hi.y() - lo.y()) - size.x() - 0.1f;
      if (along_len <= 0) continue;
      const float a = float(rng_.uniform(0.05, 0.05 + along_len)) + 0.5f * size.x();
      const float off = 0.5f * size.y() + 0.01f;
      Eigen::Vector3f pos;
      if (s == 0) pos = {lo.x() + a, lo.y() + off, z};
      else if (s == 1) pos = {lo.x() + a, hi.y() - off, z};
      else if (s == 2) pos = {lo.x() + off, lo.y() + a, z};
      else pos = {hi.x() - off, lo.y() + a, z};
      if (place(kind, pos, yaw, size, material, material2, mark)) return true;
    }
    return false;
  }

  bool free(ItemKind kind, const Eigen::Vector3f& size, int material, int material2, float margin = 0.5f) {
    for (int attempt = 0; attempt < 24; ++attempt) {
      const Eigen::Vector3f pos(float(rng_.uniform(room_.lo.x() + margin + 0.5 * size.x(), room_.hi.x() - margin - 0.5 * size.x())),
                                float(rng_.uniform(room_.lo.y() + margin + 0.5 * size.y(), room_.hi.y() - margin - 0.5 * size.y())), 0.f);
      const float yaw = float(rng_.uniform(-0.3, 0.3)) + (rng_.chance(0.5) ? 0.f : float(M_PI / 2));
      if (place(kind, pos, yaw, size, material, material2, true)) return true;
    }
    return false;
  }

  bool place(ItemKind kind, const Eigen::Vector3f& pos, float yaw, const Eigen::Vector3f& size, int material,
             int material2, bool mark) {
    const Footprint f = footprint(pos, yaw, size);
    if (f.lo.x() < room_.lo.x() - 1e-3f || f.lo.y() < room_.lo.y() - 1e-3f || f.hi.x() > room_.hi.x() + 1e-3f ||
        f.hi.y() > room_.hi.y() + 1e-3f)
      return false;
    if (mark)
      for (const Footprint& t : taken_)
        if (f.overlaps(t, 0.05f)) return false;
    Item it;
    it.kind = kind, it.position = pos, it.yaw_rad = yaw, it.size_m = size;
    it.material = material, it.material2 = material2;
    it.movable = kind == ItemKind::kChair;
    plan_.items.push_back(it);
    if (mark) taken_.push_back(f);
    last_ = it;
    return true;
  }

  // Chairs around the last placed table.
  void chairsAround(const Item& table, int count, int material, int material2) {
    const Eigen::Vector3f chair(0.46f, 0.48f, 0.9f);
    for (int k = 0; k < count; ++k) {
      const float side = (k % 2 == 0) ? 1.f : -1.f;
      const float along = count > 2 ? (float(k / 2) - 0.5f * float((count - 1) / 2)) * 0.6f : 0.f;
      const Eigen::Vector2f local(along, side * (0.5f * table.size_m.y() + 0.22f));
      const float c = std::cos(table.yaw_rad), s = std::sin(table.yaw_rad);
      const Eigen::Vector3f pos(table.position.x() + c * local.x() - s * local.y(),
                                table.position.y() + s * local.x() + c * local.y(), 0.f);
      // The chair's front (+y) faces the table.
      const float yaw = table.yaw_rad + (side > 0 ? float(M_PI) : 0.f) + float(rng_.uniform(-0.15, 0.15));
      place(ItemKind::kChair, pos, yaw, chair, material, material2, false);
    }
  }

  const Item& last() const { return last_; }
  std::vector<Footprint>& taken() { return taken_; }

 private:
  BuildingPlan& plan_;
  const Room& room_;
  Rng& rng_;
  std::vector<Footprint> taken_;
  Item last_{};
};

struct RoomMaterials {
  int wood, wood2, fabric, metal, picture, white;
};

void furnish(BuildingPlan& plan, const Room& room, Rng& rng, const RoomMaterials& m, const Footprint& door_zone) {
  RoomFurnisher f(plan, room, rng, door_zone);
  const float h = plan.height_m;
  auto pictures = [&](int n) {
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3f size(float(rng.uniform(0.5, 1.1)), 0.03f, float(rng.uniform(0.4, 0.8)));
      f.againstWall(ItemKind::kPicture, size, m.picture, m.wood2, -1, float(rng.uniform(1.2, 1.5)), false);
    }
  };
  switch (room.kind) {
    case RoomKind::kOffice: {
      const int desks = rng.integer(1, 2);
      for (int k = 0; k < desks; ++k)
        if (f.againstWall(ItemKind::kTable, {1.4f, 0.75f, 0.74f}, m.wood, m.metal)) {
          const Item desk = f.last();
          Item mon = desk;
          mon.kind = ItemKind::kMonitor, mon.size_m = {0.56f, 0.18f, 0.42f};
          mon.position.z() = 0.74f, mon.material = m.metal, mon.material2 = m.white;
          const float c = std::cos(desk.yaw_rad), s = std::sin(desk.yaw_rad);
          mon.position.x() += s * 0.18f, mon.position.y() -= c * 0.18f;  // towards the wall
          plan.items.push_back(mon);
          f.chairsAround(desk, 1, m.fabric, m.metal);
        }
      f.againstWall(ItemKind::kShelf, {float(rng.uniform(0.8, 1.6)), 0.36f, float(rng.uniform(1.6, 2.1))}, m.wood2, m.wood2);
      f.againstWall(ItemKind::kCabinet, {0.8f, 0.5f, 1.0f}, m.white, m.metal);
      pictures(rng.integer(1, 2));
      break;
    }
    case RoomKind::kLiving: {
      if (f.againstWall(ItemKind::kSofa, {float(rng.uniform(1.8, 2.4)), 0.9f, 0.85f}, m.fabric, m.wood)) {
        const Item sofa = f.last();
        const float c = std::cos(sofa.yaw_rad), s = std::sin(sofa.yaw_rad);
        const Eigen::Vector3f pos = sofa.position + Eigen::Vector3f(-s * 1.0f, c * 1.0f, 0.f);
        f.place(ItemKind::kTable, pos, sofa.yaw_rad, {1.1f, 0.6f, 0.42f}, m.wood, m.wood, true);
      }
      if (f.againstWall(ItemKind::kCabinet, {1.6f, 0.45f, 0.55f}, m.wood2, m.metal)) {
        Item tv = f.last();
        tv.kind = ItemKind::kMonitor, tv.size_m = {1.1f, 0.25f, 0.68f};
        tv.position.z() = 0.55f, tv.material = m.metal, tv.material2 = m.metal;
        plan.items.push_back(tv);
      }
      f.againstWall(ItemKind::kShelf, {1.0f, 0.35f, 1.9f}, m.wood, m.wood);
      f.free(ItemKind::kSofa, {0.9f, 0.85f, 0.8f}, m.fabric, m.wood, 0.4f);  // armchair
      pictures(rng.integer(1, 3));
      break;
    }
    case RoomKind::kMeeting: {
      const float len = std::min(3.0f, room.hi.x() - room.lo.x() - 1.6f);
      const Eigen::Vector3f size(std::max(1.6f, len), 1.1f, 0.74f);
      const Eigen::Vector3f centre(0.5f * (room.lo.x() + room.hi.x()), 0.5f * (room.lo.y() + room.hi.y()), 0.f);
      if (f.place(ItemKind::kTable, centre, float(rng.uniform(-0.05, 0.05)), size, m.wood, m.metal, true))
        f.chairsAround(f.last(), rng.integer(4, 6), m.fabric, m.metal);
      f.againstWall(ItemKind::kCabinet, {1.2f, 0.5f, 0.9f}, m.white, m.metal);
      pictures(rng.integer(1, 2));
      f.free(ItemKind::kColumn, {0.4f, 0.4f, h}, m.white, m.white, 0.2f);
      break;
    }
    case RoomKind::kKitchen: {
      const int side = rng.integer(0, 3);
      const int n = rng.integer(3, 5);
      for (int k = 0; k < n; ++k) f.againstWall(ItemKind::kCabinet, {0.6f, 0.6f, 0.9f}, m.white, m.wood, side);
      for (int k = 0; k < n - 1; ++k)
        f.againstWall(ItemKind::kCabinet, {0.6f, 0.35f, 0.7f}, m.white, m.wood, side, 1.45f, false);
      if (f.free(ItemKind::kTable, {1.2f, 0.8f, 0.75f}, m.wood, m.wood, 0.7f)) f.chairsAround(f.last(), rng.integer(2, 4), m.wood2, m.wood2);
      f.againstWall(ItemKind::kCabinet, {0.7f, 0.65f, 1.8f}, m.metal, m.metal);  // fridge
      pictures(1);
      break;
    }
    case RoomKind::kCorridor: break;
  }
}

}  // namespace

BuildingPlan makeBuildingPlan(uint64_t seed, const BuildingOptions& o) {
  BuildingPlan p;
  p.seed = seed;
  Rng rng(hash(seed, 0xb01d));
  const float h = p.height_m = float(rng.uniform(2.6, 3.0));
  const float cw = o.corridor_width_m;
  const int n = std::max(1, o.rooms_per_side);

  // Room widths along x (shared by both sides so partitions line up) and depths.
  std::vector<float> wall_x(n + 1);
  wall_x[0] = 0.f;
  for (int i = 0; i < n; ++i) wall_x[i + 1] = wall_x[i] + float(rng.uniform(4.0, 5.4)) + kInnerWall;
  const float depth[2] = {float(rng.uniform(3.8, 4.8)), float(rng.uniform(3.8, 4.8))};  // south, north
  const float corridor_wall_y = 0.5f * cw + 0.5f * kInnerWall;

  const int corridor_floor = floorMaterial(p, rng);
  const int corridor_wall = wallMaterial(p, rng);
  const int ceiling = addMaterial(p, Pattern::kNoise, rgb(0.80f, 0.80f, 0.78f), rgb(0.74f, 0.74f, 0.72f), 0.6f, rng, "ceiling");
  const int frame_mat = addMaterial(p, Pattern::kPlain, rgb(0.82f, 0.80f, 0.76f), rgb(0, 0, 0), 1.f, rng, "door frame");
  const int facade = addMaterial(p, Pattern::kNoise, rgb(0.55f, 0.52f, 0.50f), rgb(0.45f, 0.43f, 0.42f), 0.5f, rng, "facade");
  p.frame_material = frame_mat;
  p.door_material = addMaterial(p, Pattern::kWood, rgb(0.55f, 0.40f, 0.25f), rgb(0.45f, 0.32f, 0.2f), 0.15f, rng, "door");
  p.glass_material = addMaterial(p, Pattern::kNoise, rgb(0.35f, 0.42f, 0.50f), rgb(0.55f, 0.6f, 0.65f), 0.8f, rng, "window");

  // The corridor is room 0.
  Room corridor;
  corridor.id = 0, corridor.kind = RoomKind::kCorridor;
  corridor.lo = {wall_x[0] + 0.5f * kOuterWall, -0.5f * cw};
  corridor.hi = {wall_x[n] - 0.5f * kOuterWall, 0.5f * cw};
  corridor.floor_material = corridor_floor, corridor.ceiling_material = ceiling, corridor.wall_material = corridor_wall;
  p.rooms.push_back(corridor);

  const RoomKind kinds[] = {RoomKind::kOffice, RoomKind::kLiving, RoomKind::kMeeting, RoomKind::kKitchen};
  std::vector<uint64_t> layout_seed;
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < n; ++i) {
      Room r;
      r.id = int(p.rooms.size());
      r.kind = kinds[rng.integer(0, 3)];
      const float y0 = corridor_wall_y + 0.5f * kInnerWall;
      if (side == 1) r.lo = {wall_x[i] + 0.5f * kInnerWall, y0}, r.hi = {wall_x[i + 1] - 0.5f * kInnerWall, y0 + depth[1]};
      else r.lo = {wall_x[i] + 0.5f * kInnerWall, -y0 - depth[0]}, r.hi = {wall_x[i + 1] - 0.5f * kInnerWall, -y0};
      if (i == 0) r.lo.x() = wall_x[0] + 0.5f * kOuterWall;
      if (i == n - 1) r.hi.x() = wall_x[n] - 0.5f * kOuterWall;
      r.floor_material = floorMaterial(p, rng);
      r.ceiling_material = ceiling;
      r.wall_material = wallMaterial(p, rng);
      p.rooms.push_back(r);
      layout_seed.push_back(rng.next());
    }

  // Twins: room (2k+1) on the south side mirrors room (2k+1) on the north side
  // in geometry: same size (rooms share widths; depths are made equal) and the
  // same furniture layout seed, but their own materials.
  const int twins = std::min(o.twin_pairs, n);
  for (int k = 0; k < twins; ++k) {
    Room& south = p.rooms[1 + k], &north = p.rooms[1 + n + k];
    north.kind = south.kind;
    north.twin_of = south.id;
    // Equal depth: shrink the deeper one from its back wall side.
    const float ds = south.hi.y() - south.lo.y(), dn = north.hi.y() - north.lo.y();
    if (dn > ds) north.hi.y() = north.lo.y() + ds;
    else south.lo.y() = south.hi.y() - dn;
    layout_seed[n + k] = layout_seed[k];
  }
  // Unknown rooms: the last rooms on the north side.
  for (int k = 0; k < std::min(o.unknown_rooms, n - twins); ++k) p.rooms[2 * n - k].in_map = false;

  // Walls. Two half-thickness boxes per wall give each side its own material.
  auto wall = [&](Eigen::Vector2f a, Eigen::Vector2f b, float t, int left, int right, std::vector<Opening> openings = {}) {
    p.walls.push_back({a, b, t, h, left, right, std::move(openings)});
  };
  // Corridor walls, one segment per room, each with a door.
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < n; ++i) {
      const Room& r = p.rooms[1 + side * n + i];
      const float y = side == 1 ? corridor_wall_y : -corridor_wall_y;
      const float x0 = wall_x[i] + (i == 0 ? 0.5f * kOuterWall : 0.5f * kInnerWall);
      const float x1 = wall_x[i + 1] - (i == n - 1 ? 0.5f * kOuterWall : 0.5f * kInnerWall);
      // Twins keep the door at the same place relative to the room.
      Rng door_rng(layout_seed[side * n + i] ^ 0xd00d);
      const float door_at = float(door_rng.uniform(0.5, std::max(0.6, double(x1 - x0) - kDoorWidth - 0.5)));
      // Doors open into the room: north rooms lie left of the wall, south rooms right.
      Opening door{door_at, door_at + kDoorWidth, 0.f, kDoorHeight, false, float(door_rng.uniform(1.2, 1.55)), side == 1};
      // Walking +x, the left side is +y: north rooms lie left, south rooms right.
      if (side == 1) wall({x0, y}, {x1, y}, kInnerWall, r.wall_material, corridor_wall, {door});
      else wall({x0, y}, {x1, y}, kInnerWall, corridor_wall, r.wall_material, {door});
    }
  // Back (exterior) walls with windows, and partitions between rooms.
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < n; ++i) {
      const Room& r = p.rooms[1 + side * n + i];
      const float y = side == 1 ? r.hi.y() + 0.5f * kOuterWall : r.lo.y() - 0.5f * kOuterWall;
      const float x0 = r.lo.x() - 0.5f * kInnerWall, x1 = r.hi.x() + 0.5f * kInnerWall;
      std::vector<Opening> windows;
      Rng win_rng(layout_seed[side * n + i] ^ 0x5151);
      const int count = (x1 - x0) > 4.6f ? 2 : 1;
      for (int k = 0; k < count; ++k) {
        const float w = float(win_rng.uniform(1.0, 1.6));
        const float centre = (x1 - x0) * float(k + 1) / float(count + 1);
        windows.push_back({centre - 0.5f * w, centre + 0.5f * w, float(win_rng.uniform(0.8, 1.0)), float(win_rng.uniform(2.0, 2.2)), true});
      }
      // South walls are walked -x so that the room is on the left side... keep +x and swap materials.
      if (side == 1) wall({x0, y}, {x1, y}, kOuterWall, facade, r.wall_material, windows);
      else wall({x0, y}, {x1, y}, kOuterWall, r.wall_material, facade, windows);
      if (i + 1 < n) {  // partition to the next room (walk +y: left is -x side)
        const Room& next = p.rooms[1 + side * n + i + 1];
        const float x = wall_x[i + 1];
        wall({x, std::min(r.lo.y(), next.lo.y())}, {x, std::max(r.hi.y(), next.hi.y())}, kInnerWall, r.wall_material,
             next.wall_material);
      }
    }
  // End walls of the building (west and east), exterior.
  const float y_lo = p.rooms[1].lo.y() - kOuterWall, y_hi = p.rooms[1 + n].hi.y() + kOuterWall;
  for (int k = 0; k < 2; ++k) {
    const float x = wall_x[k * n];
    // Segments: south room, corridor, north room, each with its own material.
    const int south_room = 1 + (k ? n - 1 : 0), north_room = 1 + n + (k ? n - 1 : 0);
    const std::pair<float, float> spans[3] = {{y_lo, -corridor_wall_y}, {-corridor_wall_y, corridor_wall_y}, {corridor_wall_y, y_hi}};
    const int inside[3] = {p.rooms[south_room].wall_material, corridor_wall, p.rooms[north_room].wall_material};
    for (int s = 0; s < 3; ++s) {
      // Walking +y, left is -x: the west wall has the room on its right.
      if (k == 0) wall({x, spans[s].first}, {x, spans[s].second}, kOuterWall, facade, inside[s]);
      else wall({x, spans[s].first}, {x, spans[s].second}, kOuterWall, inside[s], facade);
    }
  }

  // Furniture, per room, from the room's layout seed (twins share it).
  for (int k = 1; k < int(p.rooms.size()); ++k) {
    const Room room = p.rooms[k];
    Rng frng(layout_seed[k - 1]);
    Rng mrng(hash(seed, 0xa11, uint64_t(k)));  // materials differ even for twins
    RoomMaterials m;
    m.wood = addMaterial(p, Pattern::kWood, pick(kWoodColors, mrng), pick(kWoodColors, mrng), 0.12f, mrng, "wood");
    m.wood2 = addMaterial(p, Pattern::kWood, pick(kWoodColors, mrng), pick(kWoodColors, mrng), 0.1f, mrng, "wood");
    m.fabric = addMaterial(p, Pattern::kFabric, pick(kFabricColors, mrng), pick(kFabricColors, mrng), 0.3f, mrng, "fabric");
    m.metal = addMaterial(p, Pattern::kPlain, rgb(0.18f, 0.18f, 0.2f) * float(mrng.uniform(0.8, 1.6)), rgb(0, 0, 0), 1.f, mrng, "metal");
    m.picture = addMaterial(p, Pattern::kPicture, pick(kFabricColors, mrng), rgb(0.1f, 0.08f, 0.06f), 1.f, mrng, "picture");
    m.white = addMaterial(p, Pattern::kPlain, pick(kWallColors, mrng) * 1.1f, rgb(0, 0, 0), 1.f, mrng, "laminate");
    // Keep the door swing free.
    const bool north = room.lo.y() > 0;
    const Wall& cwall = p.walls[k - 1];  // corridor walls come first, in room order
    const float door_x = cwall.start.x() + cwall.openings[0].from_m;
    Footprint door_zone;
    door_zone.lo = {door_x - 0.3f, north ? room.lo.y() : room.hi.y() - 1.3f};
    door_zone.hi = {door_x + kDoorWidth + 0.3f, north ? room.lo.y() + 1.3f : room.hi.y()};
    furnish(p, room, frng, m, door_zone);
  }
  // Corridor columns.
  for (int i = 1; i < n; ++i)
    p.items.push_back({ItemKind::kColumn, {wall_x[i], corridor_wall_y - 0.2f - 0.5f * kInnerWall, 0.f}, 0.f,
                       {0.35f, 0.35f, h}, frame_mat, frame_mat});

  // Lights: one or two ceiling lights per room, corridor lights every ~4 m, a sun.
  for (const Room& r : p.rooms) {
    const float len = r.hi.x() - r.lo.x();
    const int count = r.kind == RoomKind::kCorridor ? std::max(1, int(len / 4.f)) : (len > 4.6f ? 2 : 1);
    for (int k = 0; k < count; ++k) {
      Light L;
      L.kind = Light::kPoint;
      L.position_or_direction = {r.lo.x() + len * float(k + 0.5f) / float(count), 0.5f * (r.lo.y() + r.hi.y()), h - 0.25f};
      const float warm = float(rng.uniform(0.0, 0.15));
      L.rgb = rgb(1.0f, 0.95f - 0.5f * warm, 0.88f - warm) * (r.kind == RoomKind::kCorridor ? 1.6f : 2.2f);
      L.range_m = 7.0f;
      L.region_lo = {r.lo.x() - 0.25f, r.lo.y() - 0.25f, -0.1f};
      L.region_hi = {r.hi.x() + 0.25f, r.hi.y() + 0.25f, h + 0.1f};
      p.lights.push_back({L, r.id});
    }
  }
  {
    Light sun;
    sun.kind = Light::kDirectional;
    sun.position_or_direction = Eigen::Vector3f(0.3f, 0.8f, 0.6f).normalized();
    sun.rgb = rgb(0.9f, 0.85f, 0.75f);
    p.lights.push_back({sun, -1});
  }

  // Viewpoints: in each room, standing in free space, looking across it.
  int place_id = 0;
  for (const Room& r : p.rooms) {
    const int count = r.kind == RoomKind::kCorridor ? std::max(1, n - 1) : o.places_per_room;
    Rng prng(r.twin_of >= 0 ? layout_seed[r.twin_of - 1] ^ 0x91ace : hash(seed, 0x91ace, uint64_t(r.id)));
    for (int k = 0; k < count; ++k) {
      Place pl;
      pl.id = place_id++;
      pl.room = r.id;
      const Eigen::Vector2f size = r.hi - r.lo;
      Eigen::Vector2f pos;
      float yaw;
      if (r.kind == RoomKind::kCorridor) {
        pos = {r.lo.x() + size.x() * float(k + 1) / float(count + 1), 0.f};
        yaw = float(k % 2 ? M_PI : 0.0) + float(prng.uniform(-0.4, 0.4));
      } else {
        // Near one end of the room, looking at the other: walls, furniture and
        // the floor all in view, at 1.5-4.5 m.
        const bool first = k % 2 == 0;
        const bool along_x = size.x() > size.y();
        const float a = first ? 0.22f : 0.78f, b = float(prng.uniform(0.35, 0.65));
        pos = along_x ? Eigen::Vector2f(r.lo.x() + a * size.x(), r.lo.y() + b * size.y())
                      : Eigen::Vector2f(r.lo.x() + b * size.x(), r.lo.y() + a * size.y());
        const Eigen::Vector2f target = r.lo + 0.5f * size + Eigen::Vector2f(float(prng.uniform(-0.5, 0.5)), float(prng.uniform(-0.5, 0.5)));
        const Eigen::Vector2f d = target - pos;
        yaw = std::atan2(d.y(), d.x()) + float(prng.uniform(-0.3, 0.3));
      }
      pl.position_m = {pos.x(), pos.y(), float(prng.uniform(1.25, 1.6))};
      pl.yaw_rad = yaw;
      pl.pitch_rad = float(prng.uniform(-0.38, -0.2));
      if (k % 2 == 0 && r.kind != RoomKind::kCorridor) pl.extra_yaws_rad = {yaw - 0.6f, yaw + 0.6f};
      p.places.push_back(pl);
    }
  }
  p.ambient_rgb = rgb(0.2f, 0.2f, 0.21f);
  return p;
}

BuildingPlan applyVariant(const BuildingPlan& plan, const Variant& v) {
  BuildingPlan p = plan;
  Rng rng(hash(plan.seed, 0x7a7, v.seed));
  if (v.dynamic) {
    for (Item& it : p.items) {
      if (!it.movable) continue;
      if (rng.chance(0.6)) {
        it.position.x() += float(rng.uniform(-0.5, 0.5));
        it.position.y() += float(rng.uniform(-0.5, 0.5));
        it.yaw_rad += float(rng.uniform(-0.8, 0.8));
      }
    }
    for (Wall& w : p.walls)
      for (Opening& o : w.openings)
        if (!o.window && rng.chance(0.5)) o.door_angle_rad = float(rng.uniform(0.0, 1.5));
    for (const Room& r : p.rooms) {
      const int people = rng.integer(r.kind == RoomKind::kCorridor ? 0 : 1, 2);
      for (int k = 0; k < people; ++k) {
        Item person;
        person.kind = ItemKind::kPerson;
        // People stand in the room, but not right on a viewpoint (a query
        // camera there would see nothing but a shirt).
        for (int attempt = 0; attempt < 12; ++attempt) {
          person.position = {float(rng.uniform(r.lo.x() + 0.5, r.hi.x() - 0.5)), float(rng.uniform(r.lo.y() + 0.5, r.hi.y() - 0.5)), 0.f};
          bool clear = true;
          for (const Place& pl : p.places)
            clear &= (pl.position_m.head<2>() - person.position.head<2>()).norm() > 1.2f;
          if (clear) break;
        }
        person.yaw_rad = float(rng.uniform(-M_PI, M_PI));
        person.size_m = {0.5f, 0.3f, float(rng.uniform(1.6, 1.9))};
        person.dynamic = true;
        Material cloth;
        cloth.base_rgb = Eigen::Vector3f(float(rng.uniform(0.05, 0.7)), float(rng.uniform(0.05, 0.6)), float(rng.uniform(0.05, 0.6)));
        cloth.second_rgb = cloth.base_rgb * 0.7f;
        cloth.pattern = rng.chance(0.5) ? Pattern::kFabric : Pattern::kPlain;
        cloth.scale_m = 0.2f, cloth.seed = uint32_t(rng.next()), cloth.name = "clothes";
        p.materials.push_back(cloth);
        person.material = int(p.materials.size()) - 1;
        Material skin;
        skin.base_rgb = Eigen::Vector3f(0.6f, 0.42f, 0.32f) * float(rng.uniform(0.5, 1.2));
        skin.name = "skin";
        p.materials.push_back(skin);
        person.material2 = int(p.materials.size()) - 1;
        p.items.push_back(person);
      }
      if (r.kind != RoomKind::kCorridor && rng.chance(0.5)) {
        Item box;
        box.kind = ItemKind::kBox;
        box.position = {float(rng.uniform(r.lo.x() + 0.4, r.hi.x() - 0.4)), float(rng.uniform(r.lo.y() + 0.4, r.hi.y() - 0.4)), 0.f};
        box.yaw_rad = float(rng.uniform(-M_PI, M_PI));
        box.size_m = {float(rng.uniform(0.3, 0.7)), float(rng.uniform(0.3, 0.6)), float(rng.uniform(0.25, 0.6))};
        box.dynamic = true;
        Material card;
        card.base_rgb = Eigen::Vector3f(0.55f, 0.42f, 0.28f);
        card.name = "cardboard";
        p.materials.push_back(card);
        box.material = box.material2 = int(p.materials.size()) - 1;
        p.items.push_back(box);
      }
    }
  }
  if (v.lighting) {
    // A different time of day and different switches.
    const bool warm = rng.chance(0.5);
    const Eigen::Vector3f tint = warm ? rgb(1.0f, 0.78f, 0.55f) : rgb(0.78f, 0.88f, 1.0f);
    for (LightSpec& L : p.lights) {
      if (L.light.kind == Light::kDirectional) {
        const float az = float(rng.uniform(-M_PI, M_PI)), el = float(rng.uniform(0.15, 0.9));
        L.light.position_or_direction = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
        L.light.rgb = rgb(1, 0.95f, 0.85f) * float(rng.uniform(0.3, 1.5));
        continue;
      }
      L.light.on = rng.chance(0.7);
      L.light.rgb = L.light.rgb.cwiseProduct(tint) * float(rng.uniform(0.4, 1.7));
    }
    // Every room keeps at least one light on: real rooms are not photographed dark.
    for (const Room& r : p.rooms) {
      bool any = false;
      for (const LightSpec& L : p.lights) any |= (L.room == r.id && L.light.on);
      if (!any)
        for (LightSpec& L : p.lights)
          if (L.room == r.id) { L.light.on = true; break; }
    }
    p.ambient_rgb *= float(rng.uniform(0.5, 1.6));
  }
  return p;
}

}  // namespace facet::synth
