// Core per-frame costs on 640x480 frames: back-projection to an organised
// cloud, colour registration, PNG depth decoding. Uses 7-Scenes frames from
// FACET_DATA_DIR (env or build-time default) when present, otherwise a
// synthetic depth image of the same size, and says which in the context.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/camera.h"
#include "core/image_io.h"
#include "core/point_cloud.h"
#include "core/recording.h"

namespace {

struct Frames {
  facet::RgbdCalibration calib;
  std::vector<cv::Mat> depth, color;
  std::vector<std::filesystem::path> depth_paths;
  std::string source;
};

const Frames& frames() {
  static Frames f = [] {
    Frames out;
    const char* env = std::getenv("FACET_DATA_DIR");
    const std::filesystem::path dir = std::filesystem::path(env ? env : FACET_DATA_DIR) / "7scenes-redkitchen-seq01";
    if (std::filesystem::exists(dir)) {
      facet::RecordingOptions o;
      auto rec = facet::openRecording(dir, o);
      out.calib = rec->calibration();
      // 20 frames spread over the take, so caches see varied data.
      for (size_t i = 0; i < rec->size() && out.depth.size() < 20; i += rec->size() / 20) {
        const facet::Frame fr = rec->load(i);
        out.depth.push_back(fr.depth_raw);
        out.color.push_back(fr.color_bgr);
        out.depth_paths.push_back(fr.info.depth_path);
      }
      out.source = "7-Scenes redkitchen, 20 frames";
    } else {
      cv::Mat d(480, 640, CV_16UC1), c(480, 640, CV_8UC3);
      cv::randu(d, 800, 4000);
      cv::randu(c, 0, 255);
      out.depth.push_back(d);
      out.color.push_back(c);
      out.source = "synthetic (no FACET_DATA_DIR)";
    }
    return out;
  }();
  return f;
}

void BM_BackProject(benchmark::State& state) {
  const Frames& f = frames();
  facet::BackProjector bp(f.calib);
  facet::OrganizedCloud cloud;
  size_t i = 0;
  for (auto _ : state) {
    bp.run(f.depth[i++ % f.depth.size()], &cloud);
    benchmark::DoNotOptimize(cloud.xyz_m.data());
  }
  state.SetLabel(f.source);
  state.counters["valid_pts"] = cloud.valid_count;
}
BENCHMARK(BM_BackProject)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_RegisterColor(benchmark::State& state) {
  const Frames& f = frames();
  facet::RgbdCalibration calib = f.calib;  // the published 7-Scenes calibration
  calib.depth.fx = 598.84, calib.depth.fy = 587.62;
  calib.color.fx = 532.57, calib.color.fy = 531.54;
  calib.T_color_depth.translation() = Eigen::Vector3d(0.0234, 0.0062, 0.0105);
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % f.depth.size();
    cv::Mat out = facet::registerColorToDepth(f.depth[k], f.color[k], calib);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetLabel(f.source);
}
BENCHMARK(BM_RegisterColor)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_LoadDepthPng(benchmark::State& state) {
  const Frames& f = frames();
  if (f.depth_paths.empty()) {
    state.SkipWithError("needs the 7-Scenes data");
    return;
  }
  size_t i = 0;
  for (auto _ : state) {
    cv::Mat d = facet::loadDepthImage(f.depth_paths[i++ % f.depth_paths.size()]);
    benchmark::DoNotOptimize(d.data);
  }
  state.SetLabel(f.source);
}
BENCHMARK(BM_LoadDepthPng)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
