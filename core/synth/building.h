// A procedural building: a corridor with rooms on both sides, each room
// furnished by its kind, with doors, door frames, window recesses, columns,
// pictures and lights. The plan is pure data; buildScene() turns it into
// triangles. Variants (dynamic objects, lighting changes) modify a copy of
// the plan, so the static structure stays bit-identical across them.
//
// World frame: metres, z up, floor at z = 0; the corridor runs along +x.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/synth/scene.h"

namespace facet::synth {

enum class RoomKind : uint8_t { kOffice, kLiving, kMeeting, kKitchen, kCorridor };
const char* roomKindName(RoomKind k);

enum class ItemKind : uint8_t {
  kTable, kChair, kShelf, kCabinet, kSofa, kMonitor, kColumn, kPicture, kPerson, kBox
};

struct Item {
  ItemKind kind;
  Eigen::Vector3f position;  // floor-centre of the item (z = height of its base)
  float yaw_rad = 0;
  Eigen::Vector3f size_m;    // overall width (x), depth (y), height (z) in its own frame
  int material = 0;          // index into BuildingPlan::materials
  int material2 = 0;         // secondary material (legs, frame)
  bool movable = false;      // chairs: moved in "dynamic" variants
  bool dynamic = false;      // exists only in dynamic variants (people, boxes)
};

struct Opening {  // a door or window hole in a wall, along the wall
  float from_m, to_m;      // distance along the wall from its start
  float bottom_m, top_m;   // height
  bool window;
  float door_angle_rad = 1.4f;  // doors: 0 closed, ~1.57 open against the wall
  bool swing_left = true;       // doors open towards the wall's left side (into the room)
};

struct Wall {
  Eigen::Vector2f start, end;  // on the floor, metres
  float thickness_m;
  float height_m;
  int material_left, material_right;  // left/right seen walking from start to end
  std::vector<Opening> openings;
};

struct Room {
  int id;
  RoomKind kind;
  Eigen::Vector2f lo, hi;  // floor rectangle (inside the walls)
  int floor_material, ceiling_material, wall_material;
  int twin_of = -1;  // same geometry as that room, other materials
  bool in_map = true;  // false: its places are "unknown place" queries
};

struct LightSpec {
  Light light;
  int room = -1;  // -1: global (sun)
};

struct Place {
  int id;
  int room;
  Eigen::Vector3f position_m;  // camera centre
  float yaw_rad;               // heading of the optical axis in the x-y plane (0 = +x)
  float pitch_rad;             // negative looks down
  std::vector<float> extra_yaws_rad;  // further map images from the same position
};

struct BuildingPlan {
  uint64_t seed = 0;
  float height_m = 2.7f;
  std::vector<Material> materials;
  std::vector<Room> rooms;
  std::vector<Wall> walls;
  std::vector<Item> items;
  std::vector<LightSpec> lights;
  std::vector<Place> places;
  Eigen::Vector3f ambient_rgb{0.22f, 0.22f, 0.22f};
  int frame_material = 0, door_material = 0, glass_material = 0;
};

struct BuildingOptions {
  int rooms_per_side = 3;       // rooms north and south of the corridor
  float corridor_width_m = 2.2f;
  int twin_pairs = 1;           // room pairs with identical geometry, different colours
  int unknown_rooms = 1;        // rooms left out of the map
  int places_per_room = 2;
};

BuildingPlan makeBuildingPlan(uint64_t seed, const BuildingOptions& options = {});

// Appearance and clutter changes applied to a copy of a plan.
struct Variant {
  bool dynamic = false;   // people, moved chairs, doors at other angles, boxes
  bool lighting = false;  // intensity, colour temperature, lights off, sun direction
  uint64_t seed = 0;
};
BuildingPlan applyVariant(const BuildingPlan& plan, const Variant& variant);

Scene buildScene(const BuildingPlan& plan);

}  // namespace facet::synth
