// facet map build DIR --out MAP: local models from an RGB-D recording
// (keyframes by motion when it has poses, every N frames, or a list; images
// from one viewpoint fused), saved as a Facet map file.
// facet map show|info, edit, undo, ...: map_edit_command.cpp; export and
// import: map_export_command.cpp.
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/commands/cli_common.h"
#include "core/error.h"
#include "core/recognition/map_builder.h"
#include "maps/map_database.h"

namespace fs = std::filesystem;

namespace facet::cli {

namespace {

struct MapBuildArgs {
  std::string path, out;
  RecordingOptions rec;
  std::string calibration;
  std::string selection = "auto";
  std::string frames;  // A:B range, or a comma list with --select list
  int every = 30;
  double translation_m = 0.25, turn_deg = 20, fuse_radius_m = 0.05;
  std::string descriptor = "HSV16S";
  std::vector<double> gravity_world;
  int threads = 2;
  ParamSet params;
};


void runMapBuild(const MapBuildArgs& a) {
  auto rec = openFromFlags(a.path, a.rec, a.calibration, a.params);
  recognition::MapBuildOptions mo;
  mo.selection = a.selection;
  mo.every_n = a.every;
  mo.keyframes.min_translation_m = a.translation_m;
  mo.keyframes.min_axis_turn_deg = a.turn_deg;
  mo.fuse_radius_m = a.fuse_radius_m;
  mo.threads = a.threads;
  mo.gravity_world = parseDirection(a.gravity_world, "--gravity-world");
  if (!mo.gravity_world.isZero() && !rec->hasGroundTruth())
    throw std::invalid_argument("--gravity-world needs camera poses to carry gravity into each local model");
  if (!a.frames.empty()) {
    if (a.selection == "list") {
      std::stringstream s(a.frames);
      std::string item;
      while (std::getline(s, item, ',')) {
        try {
          mo.frames.push_back(std::stoi(item));
        } catch (const std::exception&) {
          throw std::invalid_argument("--frames: expected a comma-separated list of frame numbers, got '" + item + "'");
        }
      }
    } else {
      size_t first, last;
      parseRange(a.frames, rec->size(), &first, &last);
      mo.first = int(first), mo.last = int(last) - 1;
    }
  }
  const auto processing = recognition::frameProcessorOptionsFromParams(a.params, a.descriptor);
  ProgressBar bar("map");
  recognition::Map map = recognition::buildMap(*rec, processing, mo, [&](size_t d, size_t t) { bar.update(d, t); });
  map.params = recognition::mapBuildParams(a.params);
  maps::saveMapDatabase(map, a.out);
  size_t surfaces = 0, lines = 0, images = 0;
  for (const auto& m : map.models) surfaces += m.surfaces.size(), lines += m.lines.size(), images += m.source_frames.size();
  std::printf("map: %zu local models from %zu images of %s (%zu surfaces, %zu lines, descriptor %s) -> %s\n",
              map.models.size(), images, rec->root().string().c_str(), surfaces, lines,
              map.descriptor.empty() ? "none" : map.descriptor.c_str(), a.out.c_str());
}

}  // namespace

void addMapCommand(CLI::App& app) {
  auto* map = app.add_subcommand("map", "Build, inspect, edit, check, export and import maps of local models");
  map->require_subcommand(1);
  auto a = std::make_shared<MapBuildArgs>();
  auto* b = map->add_subcommand("build", "Build a map of local models from an RGB-D recording");
  b->add_option("recording", a->path, "Recording folder (TUM, 7-Scenes, ICL-NUIM) or a depth image")->required();
  b->add_option("--out,-o", a->out, "Map database to write (*.facetmap; replaced atomically)")->required();
  addRecordingFlags(*b, a->rec, a->calibration, a->params);
  b->add_option("--select", a->selection,
                "Which frames become local models: auto (keyframes when every frame has a pose, else every N), "
                "keyframes, every, list")
      ->check(CLI::IsMember({"auto", "keyframes", "every", "list"}))
      ->default_val(a->selection);
  b->add_option("--frames", a->frames, "Frame range A:B (B exclusive), or with --select list: 0,57,96,...");
  b->add_option("--every", a->every, "--select every: every N-th frame")->check(CLI::Range(1, 100000))->default_val(a->every);
  b->add_option("--keyframe-translation-m", a->translation_m, "Keyframes: a new one after this much motion")
      ->default_val(a->translation_m);
  b->add_option("--keyframe-turn-deg", a->turn_deg, "Keyframes: ... or this much turn of the optical axis")
      ->default_val(a->turn_deg);
  b->add_option("--fuse-radius-m", a->fuse_radius_m,
                "Consecutive selected images within this of a local model's first image fuse into it (0: never)")
      ->default_val(a->fuse_radius_m);
  b->add_option("--descriptor", a->descriptor, "Surface descriptor stored with the map (a name, or none)")
      ->default_val(a->descriptor);
  b->add_option("--gravity-world", a->gravity_world,
                "Gravity in the recording's world frame (X Y Z); each local model gets it through its pose")
      ->expected(3);
  b->add_option("--threads", a->threads, "Worker threads")->check(CLI::Range(1, 64))->default_val(a->threads);
  addParamFlags(*b, a->params, "planes");
  addParamFlags(*b, a->params, "lines");
  addParamFlags(*b, a->params, "descriptors");
  b->callback([a] { setExitCode(runGuarded([&] { runMapBuild(*a); })); });


  addMapEditCommands(*map);
  addMapExportCommands(*map);
}

}  // namespace facet::cli
