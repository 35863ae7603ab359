// glTF 2.0 export of a map, or of one localisation result, for any glTF
// viewer (Blender, three.js editor, the Khronos sample viewer, MeshLab).
// Written with tinygltf; the files pass the Khronos glTF validator.
//
// Scene layout (node names in quotes):
//   "map"                      root; its rotation turns the map frame into glTF axes (below)
//     "<model name>"           one per local model: translation + rotation = T_map_model
//       "surfaces"             one child per planar segment "surface <i>", a TRIANGLES
//                              mesh (the triangulated outline, or the extent quad of an
//                              old map without outlines), lit, double-sided
//       "lines"                LINES, one primitive per line type (occluding, intersection,
//                              colour) plus one for ignored lines
//       "frusta"               LINES, one camera frustum per source image (T_model_source)
//       "points"               POINTS with COLOR_0, when a cloud was given for the model
// Feature geometry stays in its local model's frame (metres), so a node's
// children are exactly the model's numbers.
//
// Frames. Facet's camera and model frames are x right, y down, z forward;
// glTF is +Y up, a camera looks down -Z. The "map" node's rotation R_gltf_map
// (no translation) is chosen as follows:
//   - some local model has gravity (LocalModel::gravity, the first one that
//     has it): gravity points to -Y, and the first local model's optical axis,
//     made horizontal, points to -Z (so the first camera looks "into" the
//     screen, level);
//   - otherwise: R_gltf_map = diag(1, -1, -1) * R_map_model[0]^T, so the first
//     local model's camera frame becomes glTF's (its image up is +Y, it looks
//     down -Z).
// A node's world transform is then R_gltf_map * T_map_model; the root's
// extras name the rule ("frame_rule": "gravity" | "first camera") and hold
// R_gltf_map row-major ("R_gltf_map").
//
// Metadata in `extras` (absent keys: empty):
//   map node:     source, descriptor, camera {width, height, fx, fy, cx, cy},
//                 poses_known, frame_rule, R_gltf_map, model_count
//   model node:   id, name, tags, notes, edited_utc, gravity, source_frames,
//                 surface_count, line_count
//   surface node: index (into LocalModel::surfaces), n, rho_m, centroid_m,
//                 area_m2, pixel_count, label, ignored, geometry ("outline" | "extent")
//   line primitives: type, ignored, indices (into LocalModel::lines), labels
//   frusta primitive: source_frames, depth_m
// Colours: glTF stores linear colour; Facet's sRGB colours are converted.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/recognition/hypothesis.h"
#include "core/recognition/local_model.h"

namespace facet {

struct GltfExportOptions {
  // kSegment: a distinct colour per segment; kMean: the segment's mean image
  // colour (segments without one fall back to their distinct colour).
  enum class SurfaceColour { kSegment, kMean };
  SurfaceColour surface_colour = SurfaceColour::kSegment;
  bool lines = true, frusta = true;
  // Ignored features (LocalModel edits) are drawn grey and translucent, or
  // left out when this is set.
  bool skip_ignored = false;
  // .glb (one binary file) when set or when the path ends in ".glb" (any
  // case); otherwise .gltf with its buffer embedded as a data URI.
  bool binary = false;
  double frustum_depth_m = 0.3;  // distance of a frustum's far rectangle from its camera centre
};

// A coloured point cloud in one local model's frame (metres), drawn as
// POINTS under that model's node. `rgb` is empty (grey) or one per point;
// non-finite points are skipped.
struct ColouredPoints {
  int model_id = 0;  // LocalModel::id
  std::vector<Eigen::Vector3f> points_model_m;
  std::vector<std::array<uint8_t, 3>> rgb;
};

// The rotation of the "map" node (see the header comment): map frame -> glTF.
Eigen::Matrix3d gltfFromMapRotation(const recognition::Map& map);

// Every local model of `map`. Throws InputError naming `out` when it cannot
// be written or a cloud names a local model the map does not have.
void exportMapGltf(const recognition::Map& map, const std::filesystem::path& out,
                   const GltfExportOptions& options = {}, const std::vector<ColouredPoints>& clouds = {});

// One localisation result: hypothesis `rank` of `result.ranked` (0: the
// best), its local model (and the neighbouring local models whose surfaces
// it matched) under "map" as above, and a node "query" placed at
// T_map_query = T_map_model * T_model_query holding the query's surfaces,
// lines and frustum (orange / magenta, translucent), and `query_cloud`
// (model_id ignored) in the query's frame. A node "matches" under the
// model's node draws each matched pair as a LINES segment between the
// surfaces' centroids (yellow) or the lines' midpoints (cyan).
// Extras: the map node gets "localisation" {known, decision, score,
// posterior, rank, hypotheses, generated, candidates}; the query node gets
// the hypothesis {model_id, model_name, score, posterior, refined,
// free_space_llr, contradicted, T_model_query (row-major 4x4)} and the
// "matches" node's primitives the matched index pairs and their LLRs.
// Throws InputError naming `out` when `rank` is out of range, the
// hypothesis names no local model of `map`, or the file cannot be written.
void exportLocalizationGltf(const recognition::Map& map, const recognition::LocalModel& query,
                            const recognition::RecognitionResult& result, size_t rank,
                            const std::filesystem::path& out, const GltfExportOptions& options = {},
                            const ColouredPoints* query_cloud = nullptr);

}  // namespace facet
