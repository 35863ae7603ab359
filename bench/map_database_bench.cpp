// The map database at a realistic size: 1000 local models of 40 surfaces
// (48-cell HSV16S histograms, 16 free-space samples, outlines of 60
// vertices / 60 triangles) and 30 lines each, with a ~5 KB thumbnail;
// generated deterministically. Bars (the issue's): open + load all features
// <= 0.5 s; one edit committed (rename, flag a feature) <= 20 ms; undo.
// The file lives in $TMPDIR (made once per run, removed at exit).
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "maps/map_database.h"

namespace {

namespace fs = std::filesystem;
using facet::maps::MapDatabase;
using facet::maps::ModelChange;
using facet::recognition::LocalModel;
using facet::recognition::Map;

constexpr int kModels = 1000;

Map realisticMap() {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(-1, 1);
  Map map;
  map.camera = {640, 480, 525, 525, 319.5, 239.5};
  map.descriptor = "HSV16S";
  map.source = "/data/7-scenes/redkitchen/seq-01";
  map.params = {{"planes.min_pixels", 300}};
  for (int m = 0; m < kModels; ++m) {
    LocalModel lm;
    lm.id = m;
    lm.name = "frame-" + std::to_string(m * 10);
    lm.source_frames = {lm.name};
    lm.T_model_source.push_back(Eigen::Isometry3d::Identity());
    lm.T_map_model.translation() = Eigen::Vector3d(m * 0.1, 0, 0);
    lm.gravity = Eigen::Vector3d(0, 1, 0);
    for (int k = 0; k < 40; ++k) {
      facet::recognition::ModelSurface s;
      s.n = Eigen::Vector3d(u(rng), u(rng), -2).normalized();
      s.R_model_surface = Eigen::Matrix3d::Identity();
      s.rho_m = -1.5;
      s.pixel_count = 1000 + k;
      s.area_m2 = 0.5;
      for (uint32_t c = 0; c < 48; ++c) s.descriptor.cells.push_back(c), s.descriptor.weights.push_back(1.f / 48);
      s.descriptor.samples = 1000;
      for (int i = 0; i < 16; ++i) s.samples_m.emplace_back(u(rng), u(rng), 2.f);
      for (int i = 0; i < 60; ++i) s.outline_m.emplace_back(u(rng), u(rng), 2.f);
      for (uint32_t i = 0; i < 60; ++i) s.outline_triangles.insert(s.outline_triangles.end(), {i, (i + 1) % 60, (i + 7) % 60});
      s.mean_rgb = Eigen::Vector3f(0.5f, 0.4f, 0.3f);
      lm.surfaces.push_back(std::move(s));
    }
    for (int k = 0; k < 30; ++k) {
      facet::recognition::ModelLine l;
      l.p0_m = Eigen::Vector3d(u(rng), u(rng), 2);
      l.p1_m = Eigen::Vector3d(u(rng), u(rng), 3);
      l.direction = (l.p1_m - l.p0_m).normalized();
      l.length_m = (l.p1_m - l.p0_m).norm();
      lm.lines.push_back(l);
    }
    lm.thumbnail_jpeg = {0xFF, 0xD8, 0xFF, 0xE0};
    for (int i = 0; i < 5000; ++i) lm.thumbnail_jpeg.push_back(uint8_t(rng()));
    map.models.push_back(std::move(lm));
  }
  return map;
}

struct Fixture {
  fs::path dir = fs::temp_directory_path() / ("facet-map-bench-" + std::to_string(::getpid()));
  fs::path path = dir / "bench.facetmap";
  Map map = realisticMap();
  Fixture() {
    fs::create_directories(dir);
    facet::maps::saveMapDatabase(map, path);
  }
  ~Fixture() { fs::remove_all(dir); }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_OpenAndLoadAll(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    MapDatabase db = MapDatabase::open(f.path);
    Map loaded = db.load();
    benchmark::DoNotOptimize(loaded.models.data());
  }
  const uint64_t bytes = fs::file_size(f.path);
  state.counters["file_MB"] = double(bytes) / 1e6;
  state.counters["KB_per_model"] = double(bytes) / 1e3 / kModels;
}
BENCHMARK(BM_OpenAndLoadAll)->Unit(benchmark::kMillisecond)->Iterations(5);

// Each iteration commits one edit of model 500 (the in-memory map follows).
void runEdits(benchmark::State& state, bool flag) {
  Fixture& f = fixture();
  MapDatabase db = MapDatabase::open(f.path);
  LocalModel current = f.map.models[500];
  int n = 0;
  for (auto _ : state) {
    LocalModel next = current;
    if (flag)
      next.surfaces[size_t(n % 40)].ignored = !next.surfaces[size_t(n % 40)].ignored;
    else
      next.name = "renamed " + std::to_string(n);
    db.commitEdit(flag ? "flag" : "rename", "bench", {ModelChange{500, current, next}});
    current = std::move(next);
    ++n;
  }
  const auto r = db.sizeReport();
  state.counters["log_KB_per_edit"] = double(r.log_bytes) / 1e3 / double(std::max<size_t>(1, db.history().size()));
  db.replaceAll(f.map);  // as it was, for the next benchmark
}
void BM_CommitRename(benchmark::State& state) { runEdits(state, false); }
void BM_CommitFlagFeature(benchmark::State& state) { runEdits(state, true); }
BENCHMARK(BM_CommitRename)->Unit(benchmark::kMillisecond)->Iterations(50);
BENCHMARK(BM_CommitFlagFeature)->Unit(benchmark::kMillisecond)->Iterations(50);

// Times undo alone; each is followed by an untimed redo.
void BM_Undo(benchmark::State& state) {
  Fixture& f = fixture();
  MapDatabase db = MapDatabase::open(f.path);
  LocalModel renamed = f.map.models[500];
  renamed.name = "undo me";
  db.commitEdit("rename", "bench", {ModelChange{500, f.map.models[500], renamed}});
  for (auto _ : state) {
    if (!db.undo()) state.SkipWithError("nothing to undo");
    state.PauseTiming();
    db.redo();
    state.ResumeTiming();
  }
  db.replaceAll(f.map);
}
BENCHMARK(BM_Undo)->Unit(benchmark::kMillisecond)->Iterations(50);

}  // namespace
