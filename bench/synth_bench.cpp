// Cost of one synthetic 640x480 RGB-D frame (ray cast depth, labels, shaded
// colour with shadows, Kinect noise) at a few places of the default building.
#include <benchmark/benchmark.h>

#include "core/synth/building.h"
#include "core/synth/dataset.h"
#include "core/synth/sensor.h"

namespace {

using namespace facet::synth;

struct World {
  BuildingPlan plan = makeBuildingPlan(1);
  Scene scene = buildScene(plan);
  Bvh bvh{scene.triangles};
};

const World& world() {
  static const World w;
  return w;
}

void BM_SynthFrame(benchmark::State& state) {
  const World& w = world();
  SensorModel s;
  const int threads = int(state.range(0));
  size_t i = 0, pixels = 0;
  for (auto _ : state) {
    const Place& p = w.plan.places[1 + i++ % (w.plan.places.size() - 1)];
    const SensorFrame f = renderSensorFrame(w.scene, w.bvh, cameraPose(p.position_m, p.yaw_rad, p.pitch_rad), s, i, threads);
    pixels += f.depth_raw.total();
    benchmark::DoNotOptimize(f.depth_raw.data);
  }
  state.counters["triangles"] = double(w.scene.triangles.size());
  state.SetItemsProcessed(int64_t(pixels));
}
BENCHMARK(BM_SynthFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

void BM_SynthSceneAndBvh(benchmark::State& state) {
  const World& w = world();
  for (auto _ : state) {
    const Scene s = buildScene(w.plan);
    const Bvh b(s.triangles);
    benchmark::DoNotOptimize(b.nodeCount());
  }
}
BENCHMARK(BM_SynthSceneAndBvh)->Unit(benchmark::kMillisecond);

}  // namespace
