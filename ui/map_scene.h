// What the studio's 3-D view draws of a map and of one localisation
// hypothesis, as plain geometry (render::SceneGeometry), plus a CPU pick
// index so a click on the view finds the feature under the mouse.
//
// No GL and no ImGui here: the scenes and the picking are tested without a
// window (tests/map_scene_test.cpp). Frames: buildMapScene works in the map
// frame (each local model moved by its T_map_model); buildHypothesisScene in
// the hypothesis's model frame (the query moved by h.T_model_query).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "core/recognition/hypothesis.h"
#include "core/recognition/local_model.h"
#include "render/scene_geometry.h"
#include "render/view_camera.h"

namespace facet::ui {

enum class ColorBy { Segment, Normal, Descriptor };
const char* colorByName(ColorBy c);

// One feature of a scene: a surface or a line of a local model (or of the
// query in a hypothesis scene).
struct FeatureRef {
  enum class Kind { None, Surface, Line };
  Kind kind = Kind::None;
  int model_id = -1;   // LocalModel::id
  int index = -1;      // into its surfaces or lines
  bool query = false;  // hypothesis scenes: the query's feature, not the model's
  bool valid() const { return kind != Kind::None && index >= 0; }
  bool operator==(const FeatureRef& o) const {
    return kind == o.kind && model_id == o.model_id && index == o.index && query == o.query;
  }
  bool operator!=(const FeatureRef& o) const { return !(*this == o); }
};

struct MapSceneOptions {
  ColorBy color_by = ColorBy::Descriptor;  // the surfaces' own colours: the map reads as the place
  bool surfaces = true;
  bool lines = true;
  bool frusta = true;
  // Dark outlines along every surface's boundary (the segments read as
  // separate pieces). Off by default: on llvmpipe the outlines of the
  // 15-model 7-Scenes map cost ~5 ms a redraw (~7 ms without). The selected
  // local model and the picked feature are always outlined (their highlight).
  bool edges = false;
  // Outline vertices closer than this (a grid of cells this size in the
  // scene frame) are merged before drawing and picking, and the triangles
  // they collapse dropped: the pixel-stepped outlines of real maps have far
  // more vertices than a view needs. 0: every vertex.
  float decimate_m = 0.04f;
  int selected_model_id = -1;  // drawn brighter, its frustum in the accent colour
  FeatureRef picked;           // drawn in the accent colour
  float frustum_depth_m = 0.25f;
};

// The hypothesis the 3-D view shows in Hypothesis mode. The localisation
// debugger sets it in StudioView::scene.hypothesis (pointers into its own
// result; they must stay valid until it changes `version` or clears them;
// all null: nothing to show).
struct HypothesisView {
  const recognition::LocalModel* model = nullptr;  // the map's local model h.model
  const recognition::LocalModel* query = nullptr;
  const recognition::Hypothesis* h = nullptr;
  PinholeIntrinsics camera;  // for the two frusta
  uint64_t version = 0;      // changes whenever any of the above changes
  bool valid() const { return model && query && h; }
};

// What the 3-D view shows (part of StudioView, so tests and scripts set it):
// the current frame's cloud in its camera frame, the whole map, or the
// localisation debugger's selected hypothesis.
enum class SceneMode { Frame, Map, Hypothesis };
struct SceneView {
  SceneMode mode = SceneMode::Frame;
  // Colouring, toggles and the picked feature; selected_model_id is taken
  // from the map editor's selection each frame.
  MapSceneOptions options;
  // Map mode: the current frame's cloud at its ground-truth pose. Off by
  // default: with it, orbiting on llvmpipe drops from ~50 to ~25 frames/s.
  bool cloud = false;
  // Turntable: the view orbits a little every UI frame (a look around
  // without the mouse; also how the frame rate while orbiting is measured).
  bool spin = false;
  HypothesisView hypothesis;  // Hypothesis mode: set by the localisation debugger
};


// Alpha of ignored features (grey) and of the query's features in a
// hypothesis scene: both read as "not part of the map".
constexpr uint8_t kIgnoredAlpha = 80;
constexpr uint8_t kQueryAlpha = 150;

// The pickable features of a scene, in the scene's frame.
struct ScenePickIndex {
  struct Surface {
    FeatureRef ref;
    Eigen::Vector3f box_min, box_max;  // of its triangles
    uint32_t first = 0, count = 0;     // vertices in `triangle_vertices`, 3 per triangle
  };
  struct Line {
    FeatureRef ref;
    Eigen::Vector3f p0, p1;
  };
  std::vector<Eigen::Vector3f> triangle_vertices;
  std::vector<Surface> surfaces;
  std::vector<Line> lines;
  void clear() { triangle_vertices.clear(), surfaces.clear(), lines.clear(); }
};

struct PickHit {
  FeatureRef feature;  // kind None: nothing under the ray
  float distance_m = std::numeric_limits<float>::infinity();  // along the ray to the hit
  bool hit() const { return feature.valid(); }
};

// Appends the whole map (map frame) to `out` (cleared first) and, when
// given, fills `index` with its pickable features. Surfaces without a
// triangulated outline are drawn as their extent rectangle.
void buildMapScene(const recognition::Map& map, const MapSceneOptions& options, render::SceneGeometry* out,
                   ScenePickIndex* index = nullptr);

// The hypothesis h of `query` against `model`, in the model's frame: the
// model's features, the query's moved by h.T_model_query (tinted blue,
// translucent), and a line per matched pair between the surfaces' centroids
// and the lines' midpoints (green for a positive log-likelihood ratio, red
// otherwise). The model's frustum at the origin and the query's at
// h.T_model_query use `camera`.
void buildHypothesisScene(const recognition::LocalModel& model, const recognition::LocalModel& query,
                          const recognition::Hypothesis& h, const PinholeIntrinsics& camera,
                          const MapSceneOptions& options, render::SceneGeometry* out,
                          ScenePickIndex* index = nullptr);

// The nearest feature along the ray origin + t dir (t > 0, dir need not be
// unit). A surface is hit by ray-triangle intersection; a line when the ray
// passes within tolerance_rad * t of it (a pixel tolerance as an angle). A
// line wins over a surface just in front of it: lines lie on surface edges.
PickHit pickFeature(const ScenePickIndex& index, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir,
                    float tolerance_rad);

// What a click in the 3-D view does with its pick: the hit (or nothing, on
// a miss) becomes view->options.picked, and in Map mode a hit also selects
// its local model in the map editor (`select_model`, StudioMap::selectModel).
// Returns whether the pick changed.
template <class SelectModel>
bool applyPick(const PickHit& hit, SceneView* view, int selected_model_id, SelectModel&& select_model) {
  const bool changed = view->options.picked != hit.feature;
  view->options.picked = hit.feature;
  if (hit.hit() && view->mode == SceneMode::Map && !hit.feature.query && hit.feature.model_id != selected_model_id)
    select_model(hit.feature.model_id);
  return changed;
}

// The map frame's "up": against gravity where the local models know it,
// else the mean of their cameras' -y (cameras are mostly held upright).
Eigen::Vector3f mapUp(const recognition::Map& map);

// A view of the whole map from above and behind its cameras, framing the
// map scene `geometry` (see buildMapScene).
render::OrbitView frameMapView(const recognition::Map& map, const render::SceneGeometry& geometry,
                               float fov_y_rad);

// The ray through pixel (x_px, y_px) of a width x height view (top-left
// origin), in the camera's world frame.
void viewRay(const render::ViewCamera& camera, float x_px, float y_px, int width_px, int height_px,
             Eigen::Vector3f* origin, Eigen::Vector3f* dir);

}  // namespace facet::ui
