// Facet Studio's 3-D map view: the cost of one redraw of the 7-Scenes map
// scene into a 940x470 offscreen target (what the viewport panel gets at
// 1280x800) with and without the current frame's cloud and with every
// surface outlined, of building the scene from the map (buildMapScene), of
// one pick, and of the whole studio frame while the view orbits (the app's
// own loop, BM_StudioFrameOrbitingMap). Headless through EGL.
//
// The map: FACET_VIEW_BENCH_MAP=path.facetmap, else built here from frames
// 0:500 of ../shared/data/7scenes-redkitchen-seq01 (like `facet map build
// --frames 0:500`). Skips with a message when EGL or the data are missing.
// Run: build/bench/facet_studio_view_bench
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>

#include "core/params.h"
#include "core/point_cloud.h"
#include "core/recognition/map_builder.h"
#include "core/recording.h"
#include "maps/map_database.h"
#include "render/gl.h"
#include "render/gl_context.h"
#include "render/offscreen_target.h"
#include "render/scene_renderer.h"
#include "ui/map_scene.h"
#include "ui/studio_app.h"
#include "ui/studio_model.h"

namespace {

namespace fs = std::filesystem;
using namespace facet;

constexpr int kWidth = 940, kHeight = 470;  // the 3-D view's image at 1280x800

struct Fixture {
  std::string skip;  // why the benchmarks cannot run ("" when they can)
  recognition::Map map;
  render::SceneGeometry scene, scene_with_edges, cloud;
  ui::ScenePickIndex index;
  render::OrbitView view;
  std::unique_ptr<render::GlContext> ctx;
};

fs::path dataDir() {
  const char* env = std::getenv("FACET_DATA_DIR");
  return fs::path(env ? env : FACET_DATA_DIR) / "7scenes-redkitchen-seq01";
}

Fixture& fixture() {
  static Fixture f = [] {
    Fixture f;
    const fs::path dir = dataDir();
    RecordingOptions ro;
    ro.calibration_file = fs::path(FACET_SOURCE_DIR) / "assets/calibration/7scenes-kinect.json";
    std::unique_ptr<Recording> rec;
    if (fs::is_directory(dir)) rec = openRecording(dir, ro);
    if (const char* path = std::getenv("FACET_VIEW_BENCH_MAP")) {
      f.map = maps::loadAnyMap(path);
    } else if (rec) {
      recognition::FrameProcessorOptions processing =
          recognition::frameProcessorOptionsFromParams(ParamSet(), "HSV16S");
      processing.map_extras = true;  // outlines to draw
      recognition::MapBuildOptions build;
      build.first = 0, build.last = 499;
      f.map = recognition::buildMap(*rec, processing, build);
    } else {
      f.skip = "no map: set FACET_VIEW_BENCH_MAP or provide " + dir.string();
      return f;
    }
    ui::MapSceneOptions options;
    ui::buildMapScene(f.map, options, &f.scene, &f.index);
    options.edges = true;  // every surface outlined (the "Edges" toggle)
    ui::buildMapScene(f.map, options, &f.scene_with_edges);
    f.view = ui::frameMapView(f.map, f.scene, 0.9f);
    // The current frame's cloud at its pose, at the studio's stride of 2.
    if (rec && rec->size() > 0 && rec->info(0).T_world_camera) {
      const Frame frame = rec->load(0);
      const BackProjector bp(rec->calibration());
      OrganizedCloud cloud;
      bp.run(frame.depth_raw, &cloud);
      render::appendCloud(cloud, frame.color_registered, *rec->info(0).T_world_camera, 2, &f.cloud);
      // As the viewport panel: at most 35000 points of it beside the map, 1 px.
      const size_t step = (f.cloud.points.size() + 34999) / 35000;
      std::vector<render::ColoredVertex> kept;
      for (size_t i = 0; i < f.cloud.points.size(); i += std::max<size_t>(1, step)) kept.push_back(f.cloud.points[i]);
      f.cloud.points = kept;
    }
    try {
      render::ContextOptions co;
      co.width = kWidth, co.height = kHeight;
      f.ctx = render::createGlContext("egl", co);
    } catch (const std::exception& e) {
      f.skip = std::string("EGL unavailable: ") + e.what();
    }
    return f;
  }();
  return f;
}

void drawScene(benchmark::State& state, bool with_cloud, bool edges = false) {
  Fixture& f = fixture();
  if (!f.skip.empty()) return state.SkipWithError(f.skip.c_str());
  if (!f.ctx) return state.SkipWithError("the GL context is gone (run the draw benchmarks before the studio's)");
  if (with_cloud && f.cloud.points.empty()) return state.SkipWithError("the recording's first frame has no pose");
  render::OffscreenTarget target(kWidth, kHeight);
  render::SceneRenderer map_renderer, cloud_renderer;
  map_renderer.upload(edges ? f.scene_with_edges : f.scene);
  cloud_renderer.upload(f.cloud);
  render::OrbitView view = f.view;
  for (auto _ : state) {
    view.yaw_rad += 0.01f;  // orbiting: every frame a new view
    const render::ViewCamera camera = view.camera(0.9f);
    target.bind();
    render::DrawStyle style;
    style.point_size_px = 1.f;
    if (with_cloud) {
      cloud_renderer.draw(camera, kWidth, kHeight, style);
      style.clear = false;
    }
    map_renderer.draw(camera, kWidth, kHeight, style);
    glFinish();
  }
  render::OffscreenTarget::unbind();
  state.counters["triangles"] = double(map_renderer.triangleCount());
  state.counters["line_vertices"] = double(map_renderer.lineVertexCount());
  state.counters["points"] = double(with_cloud ? cloud_renderer.pointCount() : 0);
}

void BM_DrawMapScene(benchmark::State& state) { drawScene(state, false); }
// The floor under both: clearing and finishing an empty 940x470 target.
void BM_DrawNothing(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.skip.empty()) return state.SkipWithError(f.skip.c_str());
  render::OffscreenTarget target(kWidth, kHeight);
  render::SceneRenderer renderer;
  renderer.upload(render::SceneGeometry());
  for (auto _ : state) {
    target.bind();
    renderer.draw(f.view.camera(0.9f), kWidth, kHeight);
    glFinish();
  }
  render::OffscreenTarget::unbind();
}
BENCHMARK(BM_DrawNothing)->Unit(benchmark::kMillisecond)->MinTime(1.0);
void BM_DrawMapSceneWithCloud(benchmark::State& state) { drawScene(state, true); }
void BM_DrawMapSceneWithEdges(benchmark::State& state) { drawScene(state, false, true); }

void BM_BuildMapScene(benchmark::State& state) {
  Fixture& f = fixture();
  if (f.map.models.empty()) return state.SkipWithError(f.skip.c_str());
  render::SceneGeometry scene;
  ui::ScenePickIndex index;
  ui::MapSceneOptions options;
  for (auto _ : state) {
    ui::buildMapScene(f.map, options, &scene, &index);
    benchmark::DoNotOptimize(scene.triangles.data());
  }
  state.counters["models"] = double(f.map.models.size());
}

void BM_PickFeature(benchmark::State& state) {
  Fixture& f = fixture();
  if (f.map.models.empty()) return state.SkipWithError(f.skip.c_str());
  const render::ViewCamera camera = f.view.camera(0.9f);
  int i = 0, hits = 0;
  for (auto _ : state) {
    // A sweep of pixels over the middle of the view.
    Eigen::Vector3f o, d;
    ui::viewRay(camera, float(200 + (i * 37) % 540), float(100 + (i * 53) % 270), kWidth, kHeight, &o, &d);
    const ui::PickHit hit = ui::pickFeature(f.index, o, d, 6.f * 0.9f / kHeight);
    hits += hit.hit();
    ++i;
  }
  state.counters["hit_fraction"] = double(hits) / std::max(1, i);
}

// The whole studio (ImGui + the 3-D view) at 1280x800 with the map shown
// in Map mode and the view orbiting every frame (turntable), as the app's
// own loop times it; with the recording open, so the frame cloud is shown too.
void BM_StudioFrameOrbitingMap(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.skip.empty()) return state.SkipWithError(f.skip.c_str());
  const fs::path map_path = fs::temp_directory_path() / "facet-studio-view-bench.facetmap";
  fs::remove(map_path);
  maps::MapDatabase::create(map_path, f.map);
  ui::StudioModel model;
  // 0: map only; 1: with the recording open and its cloud shown; 2: the
  // recording open, its cloud hidden; 3: as 1 but not orbiting (the 3-D
  // view is not redrawn: the rest of the UI's cost).
  const bool with_recording = state.range(0) != 0, with_cloud = state.range(0) == 1 || state.range(0) == 3;
  if (with_recording) {
    RecordingOptions ro;
    ro.calibration_file = fs::path(FACET_SOURCE_DIR) / "assets/calibration/7scenes-kinect.json";
    if (!model.openRecording(dataDir(), ro)) return state.SkipWithError(model.openError().c_str());
  }
  if (!model.map().openMap(map_path)) return state.SkipWithError(model.map().lastMessage().c_str());
  model.view().left = ui::LeftPanel::Map;
  model.view().scene.mode = ui::SceneMode::Map;
  model.view().scene.cloud = with_cloud;
  model.view().scene.spin = state.range(0) != 3;
  // The studio's EGL context ends the EGL display when it goes, which would
  // take the fixture's context with it: release that one first (this
  // benchmark is registered last).
  f.ctx.reset();
  ui::StudioOptions o;
  o.backend = "egl";
  o.frames = 5;
  ui::runStudio(model, o);  // warm-up: llvmpipe compiles the shaders once per process
  o.frames = 150;
  double seconds = 0;
  int frames = 0;
  for (auto _ : state) {
    const ui::StudioRunResult r = ui::runStudio(model, o);
    // Each run's first frame also uploads the map and the frame images.
    seconds += r.seconds, frames += r.frames_rendered;
  }
  fs::remove(map_path);
  state.counters["ms_per_ui_frame"] = frames ? 1e3 * seconds / frames : 0;
  state.counters["ui_fps"] = seconds > 0 ? frames / seconds : 0;
}

BENCHMARK(BM_DrawMapScene)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DrawMapSceneWithCloud)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DrawMapSceneWithEdges)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_BuildMapScene)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PickFeature)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StudioFrameOrbitingMap)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
