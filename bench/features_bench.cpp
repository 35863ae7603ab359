// Cost of planar segmentation per 640 x 480 depth frame, single thread:
// facet::features::PlaneSegmenter on 7-Scenes redkitchen (100 frames, every
// 10th; $FACET_DATA_DIR or the build-time default) and on synthetic frames,
// and OpenCV contrib's cv::rgbd::RgbdPlane on the same 7-Scenes clouds as a
// peer. Back-projection is done beforehand (it is timed in facet_bench).
// Counters: median_ms per frame (the bar: <= 5 ms), segments per frame, and
// for the peer ratio_to_facet = its median / PlaneSegmenter's.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <opencv2/rgbd.hpp>
#include <string>
#include <vector>

#include "core/features/planes.h"
#include "core/point_cloud.h"
#include "core/recording.h"
#include "core/synth/building.h"
#include "core/synth/dataset.h"
#include "core/synth/sensor.h"

namespace {

using namespace facet;

struct Clouds {
  PinholeIntrinsics K;
  std::vector<OrganizedCloud> clouds;
  std::string source;
};

const Clouds& sevenScenes() {
  static const Clouds c = [] {
    Clouds out;
    const char* env = std::getenv("FACET_DATA_DIR");
    const std::filesystem::path dir =
        std::filesystem::path(env ? env : FACET_DATA_DIR) / "7scenes-redkitchen-seq01";
    if (!std::filesystem::exists(dir)) return out;
    auto rec = openRecording(dir);
    out.K = rec->calibration().depth;
    const BackProjector bp(rec->calibration());
    for (size_t i = 0; i < rec->size() && out.clouds.size() < 100; i += 10) {
      out.clouds.emplace_back();
      bp.run(rec->load(i).depth_raw, &out.clouds.back());
    }
    out.source = "7-Scenes redkitchen seq01";
    return out;
  }();
  return c;
}

const Clouds& synthetic() {
  static const Clouds c = [] {
    Clouds out;
    using namespace facet::synth;
    const BuildingPlan plan = makeBuildingPlan(1);
    const Scene scene = buildScene(plan);
    const Bvh bvh(scene.triangles);
    SensorModel s;
    out.K = s.K;
    RgbdCalibration calib;
    calib.depth = calib.color = s.K;
    calib.depth_units_per_m = s.depth_units_per_m;
    const BackProjector bp(calib);
    for (size_t i = 1; i < plan.places.size() && out.clouds.size() < 12; ++i) {
      const Place& p = plan.places[i];
      const SensorFrame f =
          renderSensorFrame(scene, bvh, cameraPose(p.position_m, p.yaw_rad, p.pitch_rad), s, i, 2);
      out.clouds.emplace_back();
      bp.run(f.depth_raw, &out.clouds.back());
    }
    out.source = "synthetic";
    return out;
  }();
  return c;
}

double facet_median_ms = 0;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

void runFacet(benchmark::State& state, const Clouds& c, bool remember) {
  if (c.clouds.empty()) {
    state.SkipWithError("no frames (FACET_DATA_DIR/7scenes-redkitchen-seq01 missing)");
    return;
  }
  features::PlaneSegmenter seg(c.K);
  features::PlaneSegmentation out;
  std::vector<double> ms;
  size_t i = 0, segments = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    seg.run(c.clouds[i++ % c.clouds.size()], &out);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    segments += out.segments.size();
    benchmark::DoNotOptimize(out.labels.data);
  }
  state.counters["median_ms"] = median(ms);
  state.counters["segments"] = double(segments) / double(std::max<size_t>(i, 1));
  if (remember) facet_median_ms = median(ms);
  state.SetLabel(c.source);
}

void BM_PlaneSegmenter_7Scenes(benchmark::State& state) { runFacet(state, sevenScenes(), true); }
BENCHMARK(BM_PlaneSegmenter_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_PlaneSegmenter_Synthetic(benchmark::State& state) { runFacet(state, synthetic(), false); }
BENCHMARK(BM_PlaneSegmenter_Synthetic)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The peer: OpenCV's RgbdPlane (Holz et al. style block growing) with its
// defaults except a 500-point minimum like ours. Input is CV_32FC3 points.
void BM_RgbdPlane_7Scenes(benchmark::State& state) {
  const Clouds& c = sevenScenes();
  if (c.clouds.empty()) {
    state.SkipWithError("no frames");
    return;
  }
  std::vector<cv::Mat> points;
  for (const OrganizedCloud& cl : c.clouds)
    points.push_back(cv::Mat(cl.height, cl.width, CV_32FC3, const_cast<float*>(cl.xyz_m.data())).clone());
  cv::rgbd::RgbdPlane plane(cv::rgbd::RgbdPlane::RGBD_PLANE_METHOD_DEFAULT);
  plane.setMinSize(500);
  cv::Mat mask, coefficients;
  std::vector<double> ms;
  size_t i = 0, segments = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    plane(points[i++ % points.size()], mask, coefficients);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    segments += size_t(coefficients.rows);
  }
  state.counters["median_ms"] = median(ms);
  state.counters["segments"] = double(segments) / double(std::max<size_t>(i, 1));
  if (facet_median_ms > 0) state.counters["ratio_to_facet"] = median(ms) / facet_median_ms;
  state.SetLabel(c.source);
}
BENCHMARK(BM_RgbdPlane_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
