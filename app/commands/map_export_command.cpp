// facet map export MAP --gltf OUT | --json OUT: a map as a glTF 2.0 scene
// (Blender, three.js, the Khronos viewer) or as JSON (maps/map_json_schema.md);
// facet map import JSON --out MAP: the JSON back into a map database.
#include <cstdio>
#include <filesystem>
#include <map>

#include "app/commands/cli_common.h"
#include "core/error.h"
#include "core/point_cloud.h"
#include "maps/gltf_export.h"
#include "maps/map_database.h"
#include "maps/map_json.h"

namespace fs = std::filesystem;

namespace facet::cli {

namespace {

struct ExportArgs {
  std::string map, gltf, json;
  std::string colour = "segment";
  bool skip_ignored = false, no_lines = false, no_frusta = false;
  std::string cloud;  // recording for the point clouds ("" none, "source": the map's own)
  int cloud_stride_px = 4;
  RecordingOptions rec;
  std::string calibration;
  ParamSet rec_params;
};

// Each local model's reference image back-projected (every stride-th pixel
// of every stride-th row), in the model frame, coloured.
std::vector<ColouredPoints> cloudsOf(const recognition::Map& map, const ExportArgs& a) {
  const std::string path = a.cloud == "source" ? map.source : a.cloud;
  auto rec = openFromFlags(path, a.rec, a.calibration, a.rec_params);
  checkSameCamera(map.camera, *rec, a.map);
  std::map<std::string, size_t> frame_of;
  for (size_t i = 0; i < rec->size(); ++i) frame_of[rec->info(i).name] = i;
  BackProjector back(rec->calibration());
  OrganizedCloud cloud;
  std::vector<ColouredPoints> out;
  ProgressBar bar("point clouds");
  for (size_t k = 0; k < map.models.size(); ++k) {
    bar.update(k, map.models.size());
    const auto& m = map.models[k];
    if (m.source_frames.empty()) continue;
    auto f = frame_of.find(m.source_frames.front());
    if (f == frame_of.end())
      throw InputError(rec->root(), "has no frame " + m.source_frames.front() + " (local model " +
                                        std::to_string(m.id) + "'s image): is this the recording the map was built from?");
    const Frame frame = rec->load(f->second);
    back.run(frame.depth_raw, &cloud);
    ColouredPoints p = framePoints(frame, cloud, a.cloud_stride_px);
    p.model_id = m.id;
    out.push_back(std::move(p));
  }
  bar.update(map.models.size(), map.models.size());
  return out;
}

void runExport(const ExportArgs& a) {
  if (a.gltf.empty() && a.json.empty()) throw std::invalid_argument("nothing to export: give --gltf OUT and/or --json OUT");
  const recognition::Map map = maps::loadAnyMap(a.map);
  if (!a.json.empty()) {
    maps::exportMapJson(map, a.json);
    std::printf("export: %zu local models of %s -> %s (JSON, schema version %d)\n", map.models.size(), a.map.c_str(),
                a.json.c_str(), maps::kMapJsonVersion);
  }
  if (!a.gltf.empty()) {
    GltfExportOptions o;
    o.surface_colour = a.colour == "mean" ? GltfExportOptions::SurfaceColour::kMean : GltfExportOptions::SurfaceColour::kSegment;
    o.skip_ignored = a.skip_ignored;
    o.lines = !a.no_lines;
    o.frusta = !a.no_frusta;
    const std::vector<ColouredPoints> clouds = a.cloud.empty() ? std::vector<ColouredPoints>{} : cloudsOf(map, a);
    exportMapGltf(map, a.gltf, o, clouds);
    size_t points = 0;
    for (const auto& c : clouds) points += c.points_model_m.size();
    std::printf("export: %zu local models of %s -> %s (glTF 2.0%s)\n", map.models.size(), a.map.c_str(), a.gltf.c_str(),
                points ? (", " + std::to_string(points) + " points").c_str() : "");
  }
}

}  // namespace

void addMapExportCommands(CLI::App& map) {
  auto a = std::make_shared<ExportArgs>();
  auto* e = map.add_subcommand("export", "Write a map as a glTF 2.0 scene (--gltf) and/or as JSON (--json)");
  e->add_option("map", a->map, "Map file")->required();
  e->add_option("--gltf", a->gltf, "glTF file to write (.glb: binary; .gltf: JSON with an embedded buffer)");
  e->add_option("--json", a->json, "JSON file to write (the schema of maps/map_json_schema.md)");
  e->add_option("--colour", a->colour, "glTF: surfaces coloured per segment or by their mean image colour")
      ->check(CLI::IsMember({"segment", "mean"}))
      ->default_val(a->colour);
  e->add_flag("--skip-ignored", a->skip_ignored, "glTF: leave out features flagged as ignored (default: drawn grey)");
  e->add_flag("--no-lines", a->no_lines, "glTF: no line segments");
  e->add_flag("--no-frusta", a->no_frusta, "glTF: no camera frusta");
  e->add_option("--cloud", a->cloud,
                "glTF: add each local model's image as a coloured point cloud, read from this recording "
                "(\"source\": the one the map was built from)");
  e->add_option("--cloud-stride-px", a->cloud_stride_px, "glTF: every N-th pixel of every N-th row")
      ->check(CLI::Range(1, 64))
      ->default_val(a->cloud_stride_px);
  addRecordingFlags(*e, a->rec, a->calibration, a->rec_params);
  e->callback([a] { setExitCode(runGuarded([&] { runExport(*a); })); });

  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto* i = map.add_subcommand("import", "Read a map JSON (facet map export --json) into a new map database");
  i->add_option("json", *in, "JSON file")->required();
  i->add_option("--out,-o", *out, "Map database to write (*.facetmap; replaced atomically)")->required();
  i->callback([in, out] {
    setExitCode(runGuarded([&] {
      const recognition::Map map = maps::importMapJson(*in);
      maps::saveMapDatabase(map, *out);
      std::printf("import: %zu local models from %s -> %s\n", map.models.size(), in->c_str(), out->c_str());
    }));
  });
}

}  // namespace facet::cli
