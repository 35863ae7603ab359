// Place recognition per query, single thread, on the 7-Scenes protocol of
// `facet eval recognition` (redkitchen seq01, frames 0-999; colour registered
// to depth through assets/calibration/7scenes-kinect.json). Queries: frames
// 500, 505, ..., 995 (100). Options: the registry defaults
// (frameProcessorOptionsFromParams(ParamSet{}, "HSV16S"), one feature thread;
// recognizerOptionsFromParams(ParamSet{})). Maps, query frames and query
// local models are made once, lazily, in untimed setup (only what the filter
// selects); each benchmark builds its FrameProcessor / Recognizer before the
// loop and makes one untimed warm-up call. Every iteration takes the next
// query (300 iterations: each query 3 times) and is timed on its own (manual
// time); the reported Time is the mean, the counters give the distribution:
// median_ms and p90_ms (wall) over all iterations, and cpu_median_ms (this
// thread's CPU time: what the wall time would be on an otherwise idle core).
//
//   BM_Localize/keyframes15          Recognizer::localize of a prepared query
//                                    LocalModel against the protocol's map (the
//                                    keyframes of frames 0-499 at 0.25 m / 20 deg,
//                                    no fusion: 15 local models). Bar: median <= 20 ms
//   BM_ProcessAndLocalize/keyframes15  FrameProcessor::process of a pre-loaded Frame
//                                    (Recording::load -- JPEG decode and colour
//                                    registration -- not timed) then localize.
//                                    Bar: median <= 30 ms; process_median_ms and
//                                    localize_median_ms are the two parts alone
//   BM_Localize/models500            as the first against every frame 0-499 as its
//                                    own local model (500). Aim: <= 5x keyframes15;
//                                    ratio_to_keyframes15 when both ran
//   BM_BuildMap/keyframes15          buildMap of the keyframes15 map, one thread,
//                                    frame loading included, one iteration
//
// Run: build/bench/facet_recognition_bench [--benchmark_filter=BM_Localize/keyframes15]
// (the data folder: $FACET_DATA_DIR or the configured FACET_DATA_DIR; missing:
// every benchmark is skipped with an error).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/params.h"
#include "core/recognition/local_model.h"
#include "core/recognition/map_builder.h"
#include "core/recognition/model_builder.h"
#include "core/recognition/recognizer.h"
#include "core/recording.h"

namespace {

using namespace facet;
using Clock = std::chrono::steady_clock;

constexpr int kIterations = 300;  // a multiple of the 100 queries

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// This thread's CPU time (ms): on a shared machine the wall time also counts
// the time the thread waited for the core.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Nearest-rank percentile (p in (0, 100]).
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank = size_t(std::ceil(p / 100.0 * double(v.size())));
  return v[std::min(v.size(), std::max<size_t>(rank, 1)) - 1];
}

recognition::FrameProcessorOptions processingOptions() {
  recognition::FrameProcessorOptions o = recognition::frameProcessorOptionsFromParams(ParamSet{}, "HSV16S");
  o.features.threads = 1;
  return o;
}

struct SevenScenes {
  std::string error;  // non-empty: skip
  std::unique_ptr<Recording> rec;
};

const SevenScenes& sevenScenes() {
  static const SevenScenes s = [] {
    SevenScenes out;
    const char* env = std::getenv("FACET_DATA_DIR");
    const std::filesystem::path dir = std::filesystem::path(env ? env : FACET_DATA_DIR) / "7scenes-redkitchen-seq01";
    if (!std::filesystem::exists(dir)) {
      out.error = "7-Scenes not found at " + dir.string() + ": benchmark skipped";
      return out;
    }
    try {
      RecordingOptions ro;
      ro.format = "7scenes";
      ro.calibration_file = std::filesystem::path(FACET_SOURCE_DIR) / "assets/calibration/7scenes-kinect.json";
      out.rec = openRecording(dir, ro);
      if (out.rec->size() < 1000)
        out.error = dir.string() + " has " + std::to_string(out.rec->size()) + " frames, the protocol needs 0-999";
    } catch (const std::exception& e) {
      out.error = std::string("7-Scenes: ") + e.what();
    }
    if (!out.error.empty()) out.rec.reset();
    return out;
  }();
  return s;
}

struct Queries {
  std::string error;
  std::vector<Frame> frames;                     // loaded (decoded, colour registered)
  std::vector<recognition::LocalModel> models;  // processed once
};

const Queries& queries() {
  static const Queries q = [] {
    Queries out;
    const SevenScenes& s = sevenScenes();
    if (!s.error.empty()) {
      out.error = s.error;
      return out;
    }
    try {
      recognition::FrameProcessor proc(s.rec->calibration(), processingOptions());
      for (size_t f = 500; f <= 995; f += 5) {
        Frame frame = s.rec->load(f);
        frame.color_bgr.release();  // not used by the processing (color_registered is)
        out.models.push_back(proc.process(frame));
        out.frames.push_back(std::move(frame));
      }
    } catch (const std::exception& e) {
      out.error = std::string("7-Scenes queries: ") + e.what();
    }
    return out;
  }();
  return q;
}

struct MapCase {
  std::string error;
  recognition::Map map;
  std::string label;
};

recognition::MapBuildOptions keyframesOptions(int threads) {
  recognition::MapBuildOptions mo;
  mo.selection = "keyframes";
  mo.first = 0, mo.last = 499;
  mo.fuse_radius_m = 0;
  mo.threads = threads;
  return mo;
}

MapCase buildCase(const recognition::MapBuildOptions& mo, const std::string& what) {
  MapCase out;
  const SevenScenes& s = sevenScenes();
  if (!s.error.empty()) {
    out.error = s.error;
    return out;
  }
  try {
    out.map = recognition::buildMap(*s.rec, processingOptions(), mo);
    out.label = "7-Scenes redkitchen seq01, " + what + ": " + std::to_string(out.map.models.size()) +
                " local models, 100 queries";
  } catch (const std::exception& e) {
    out.error = std::string("7-Scenes map: ") + e.what();
  }
  return out;
}

const MapCase& keyframes15() {
  static const MapCase m = buildCase(keyframesOptions(2), "keyframes of 0-499");
  return m;
}

const MapCase& models500() {
  static const MapCase m = [] {
    recognition::MapBuildOptions mo;
    mo.selection = "every";
    mo.every_n = 1;
    mo.first = 0, mo.last = 499;
    mo.fuse_radius_m = 0;
    mo.threads = 2;  // setup only
    return buildCase(mo, "every frame of 0-499");
  }();
  return m;
}

double keyframes15_median_ms = 0;  // for models500's ratio

// process == false: localise the prepared query local models; true: process
// the pre-loaded frames, then localise.
void runLocalize(benchmark::State& state, const MapCase& mc, bool process) {
  const Queries& q = queries();
  const std::string& error = !mc.error.empty() ? mc.error : q.error;
  if (!error.empty()) {
    state.SkipWithError(error.c_str());
    return;
  }
  recognition::Recognizer recognizer(mc.map, recognition::recognizerOptionsFromParams(ParamSet{}));
  std::unique_ptr<recognition::FrameProcessor> proc;
  if (process) proc = std::make_unique<recognition::FrameProcessor>(sevenScenes().rec->calibration(), processingOptions());
  // Untimed warm-up: first-use allocations of the scratch buffers.
  if (proc) benchmark::DoNotOptimize(proc->process(q.frames[0]).surfaces.size());
  benchmark::DoNotOptimize(recognizer.localize(q.models[0]).score);

  std::vector<double> total_ms, cpu_ms, process_ms, localize_ms;
  total_ms.reserve(kIterations), cpu_ms.reserve(kIterations);
  process_ms.reserve(kIterations), localize_ms.reserve(kIterations);
  double generated = 0, known = 0;
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % q.models.size();
    const double c0 = threadCpuMs();
    const auto t0 = Clock::now();
    double p_ms = 0;
    recognition::RecognitionResult r;
    if (proc) {
      const recognition::LocalModel m = proc->process(q.frames[k]);
      p_ms = msSince(t0);
      const auto t1 = Clock::now();
      r = recognizer.localize(m);
      localize_ms.push_back(msSince(t1));
    } else {
      r = recognizer.localize(q.models[k]);
      localize_ms.push_back(msSince(t0));
    }
    const double ms = msSince(t0);
    cpu_ms.push_back(threadCpuMs() - c0);
    state.SetIterationTime(ms / 1000.0);
    benchmark::DoNotOptimize(r.score);
    total_ms.push_back(ms);
    process_ms.push_back(p_ms);
    generated += r.generated;
    known += r.known ? 1 : 0;
  }
  const double n = double(std::max<size_t>(i, 1));
  state.counters["median_ms"] = median(total_ms);
  state.counters["p90_ms"] = percentile(total_ms, 90);
  state.counters["cpu_median_ms"] = median(cpu_ms);
  if (proc) {
    state.counters["process_median_ms"] = median(process_ms);
    state.counters["localize_median_ms"] = median(localize_ms);
  }
  state.counters["models"] = double(mc.map.models.size());
  state.counters["hypotheses"] = generated / n;  // generated and scored per query
  state.counters["known"] = known / n;           // fraction answered with a place
  state.SetLabel(mc.label);
}

void BM_LocalizeKeyframes15(benchmark::State& state) {
  runLocalize(state, keyframes15(), false);
  if (!state.error_occurred()) keyframes15_median_ms = state.counters["median_ms"];
}

void BM_ProcessAndLocalizeKeyframes15(benchmark::State& state) { runLocalize(state, keyframes15(), true); }

void BM_LocalizeModels500(benchmark::State& state) {
  runLocalize(state, models500(), false);
  if (!state.error_occurred() && keyframes15_median_ms > 0)
    state.counters["ratio_to_keyframes15"] = state.counters["median_ms"] / keyframes15_median_ms;
}

void BM_BuildMapKeyframes15(benchmark::State& state) {
  const SevenScenes& s = sevenScenes();
  if (!s.error.empty()) {
    state.SkipWithError(s.error.c_str());
    return;
  }
  const recognition::FrameProcessorOptions po = processingOptions();
  const recognition::MapBuildOptions mo = keyframesOptions(1);
  size_t models = 0;
  for (auto _ : state) {
    try {
      const recognition::Map map = recognition::buildMap(*s.rec, po, mo);
      models = map.models.size();
    } catch (const std::exception& e) {
      state.SkipWithError((std::string("7-Scenes map: ") + e.what()).c_str());
      break;
    }
  }
  state.counters["models"] = double(models);
  state.SetLabel("7-Scenes redkitchen seq01, keyframes of 0-499, one thread, frame loading included");
}

void registerAll() {
  benchmark::RegisterBenchmark("BM_Localize/keyframes15", BM_LocalizeKeyframes15)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(kIterations)
      ->UseManualTime();
  benchmark::RegisterBenchmark("BM_ProcessAndLocalize/keyframes15", BM_ProcessAndLocalizeKeyframes15)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(kIterations)
      ->UseManualTime();
  benchmark::RegisterBenchmark("BM_Localize/models500", BM_LocalizeModels500)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(kIterations)
      ->UseManualTime();
  benchmark::RegisterBenchmark("BM_BuildMap/keyframes15", BM_BuildMapKeyframes15)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
}
const int kRegistered = (registerAll(), 0);

}  // namespace
