// Cost of planar segmentation per 640 x 480 depth frame, single thread:
// facet::features::PlaneSegmenter on 7-Scenes redkitchen (100 frames, every
// 10th; $FACET_DATA_DIR or the build-time default) and on synthetic frames,
// and OpenCV contrib's cv::rgbd::RgbdPlane on the same 7-Scenes clouds as a
// peer. Back-projection is done beforehand (it is timed in facet_bench).
// Counters: median_ms per frame (the bar: <= 5 ms), segments per frame, and
// for the peer ratio_to_facet = its median / PlaneSegmenter's.
//
// 3-D line segments on the same frames: facet::features::LineExtractor
// (planes computed beforehand; bar <= 4 ms median), OpenCV contrib's
// cv::ximgproc::FastLineDetector (2-D only, on the grey image, defaults) as a
// peer with ratio_to_facet = its median / LineExtractor's, and
// PlaneSegmenter + LineExtractor together, and the whole FeatureExtractor
// (planes, outlines, lines: the bar of <= 10 ms). The outline stage alone:
// OutlineBuilder on the same precomputed plane segmentations (bar <= 1.5 ms).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>
#include <opencv2/ximgproc/fast_line_detector.hpp>
#include <string>
#include <vector>

#include "core/features/extractor.h"
#include "core/features/lines.h"
#include "core/features/outline.h"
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
  std::vector<cv::Mat> grays;  // CV_8UC1 colour as recorded (7-Scenes: not registered to depth)
  // CV_8UC3 colour registered to depth, as `facet features` and map building
  // give the segmenter (its step split needs colour).
  std::vector<cv::Mat> colours;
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
      const Frame f = rec->load(i);
      out.clouds.emplace_back();
      bp.run(f.depth_raw, &out.clouds.back());
      out.grays.emplace_back();
      if (!f.color_bgr.empty()) cv::cvtColor(f.color_bgr, out.grays.back(), cv::COLOR_BGR2GRAY);
      out.colours.push_back(f.color_registered);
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
      out.grays.emplace_back();
      cv::cvtColor(f.color_bgr, out.grays.back(), cv::COLOR_BGR2GRAY);
      out.colours.push_back(f.color_bgr);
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

void runFacet(benchmark::State& state, const Clouds& c, bool remember,
              const features::PlaneSegmenterOptions& po = {}) {
  if (c.clouds.empty()) {
    state.SkipWithError("no frames (FACET_DATA_DIR/7scenes-redkitchen-seq01 missing)");
    return;
  }
  features::PlaneSegmenter seg(c.K, po);
  features::PlaneSegmentation out;
  std::vector<double> ms;
  size_t i = 0, segments = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const size_t k = i++ % c.clouds.size();
    seg.run(c.clouds[k], c.colours[k], &out);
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

// With the fine pass (planes.fine_cell_size_px = 8, off by default).
void BM_PlaneSegmenterFinePass_7Scenes(benchmark::State& state) {
  features::PlaneSegmenterOptions o;
  o.fine_cell_size_px = 8;
  runFacet(state, sevenScenes(), false, o);
}
BENCHMARK(BM_PlaneSegmenterFinePass_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_PlaneSegmenter_Synthetic(benchmark::State& state) { runFacet(state, synthetic(), false); }
BENCHMARK(BM_PlaneSegmenter_Synthetic)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The peer: OpenCV's RgbdPlane (Holz et al. style block growing) with its
// defaults except a 500-point minimum like ours. Input is CV_32FC3 points.
struct RgbdPeer {
  std::vector<cv::Mat> points;
  cv::rgbd::RgbdPlane plane{cv::rgbd::RgbdPlane::RGBD_PLANE_METHOD_DEFAULT};
  explicit RgbdPeer(const Clouds& c) {
    for (const OrganizedCloud& cl : c.clouds)
      points.push_back(cv::Mat(cl.height, cl.width, CV_32FC3, const_cast<float*>(cl.xyz_m.data())).clone());
    plane.setMinSize(500);
  }
};

void BM_RgbdPlane_7Scenes(benchmark::State& state) {
  const Clouds& c = sevenScenes();
  if (c.clouds.empty()) {
    state.SkipWithError("no frames");
    return;
  }
  RgbdPeer peer(c);
  cv::Mat mask, coefficients;
  std::vector<double> ms;
  size_t i = 0, segments = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    peer.plane(peer.points[i++ % peer.points.size()], mask, coefficients);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    segments += size_t(coefficients.rows);
  }
  state.counters["median_ms"] = median(ms);
  state.counters["segments"] = double(segments) / double(std::max<size_t>(i, 1));
  if (facet_median_ms > 0) state.counters["ratio_to_facet"] = median(ms) / facet_median_ms;
  state.SetLabel(c.source);
}
BENCHMARK(BM_RgbdPlane_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Facet and RgbdPlane alternating frame by frame, so both see the same load:
// this machine's speed drifts by 20-50 % within a minute, which the separate
// runs above put into their ratio. Counters: each one's median, and the
// median of the per-frame ratios RgbdPlane / Facet (the steadiest figure).
void BM_PlanesInterleaved_7Scenes(benchmark::State& state) {
  const Clouds& c = sevenScenes();
  if (c.clouds.empty()) {
    state.SkipWithError("no frames");
    return;
  }
  RgbdPeer peer(c);
  cv::Mat mask, coefficients;
  features::PlaneSegmenter seg(c.K, features::PlaneSegmenterOptions{});
  features::PlaneSegmentation out;
  std::vector<double> facet_ms, peer_ms, ratio;
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % c.clouds.size();
    const auto t0 = std::chrono::steady_clock::now();
    peer.plane(peer.points[k], mask, coefficients);
    const auto t1 = std::chrono::steady_clock::now();
    seg.run(c.clouds[k], c.colours[k], &out);
    const auto t2 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.labels.data);
    peer_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    facet_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    ratio.push_back(peer_ms.back() / std::max(facet_ms.back(), 1e-9));
  }
  state.counters["facet_median_ms"] = median(facet_ms);
  state.counters["rgbd_median_ms"] = median(peer_ms);
  state.counters["ratio_to_facet"] = median(ratio);
  state.SetLabel(c.source);
}
BENCHMARK(BM_PlanesInterleaved_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(4.0);

// Plane segmentations of every frame, computed once (not timed by the line
// benchmarks).
const std::vector<features::PlaneSegmentation>& planesOf(const Clouds& c) {
  static std::map<const Clouds*, std::vector<features::PlaneSegmentation>> cache;  // nodes never move
  auto it = cache.find(&c);
  if (it != cache.end()) return it->second;
  std::vector<features::PlaneSegmentation>& planes = cache[&c];
  planes.resize(c.clouds.size());
  features::PlaneSegmenter seg(c.K);
  for (size_t i = 0; i < c.clouds.size(); ++i) seg.run(c.clouds[i], c.colours[i], &planes[i]);
  return planes;
}

double lines_median_ms = 0;

void runLines(benchmark::State& state, const Clouds& c, bool remember) {
  if (c.clouds.empty()) {
    state.SkipWithError("no frames (FACET_DATA_DIR/7scenes-redkitchen-seq01 missing)");
    return;
  }
  const std::vector<features::PlaneSegmentation>& planes = planesOf(c);
  features::LineExtractor lx(c.K);
  features::LineSet out;
  std::vector<double> ms;
  size_t i = 0, lines = 0, occluding = 0, intersections = 0;
  for (auto _ : state) {
    const size_t k = i++ % c.clouds.size();
    const auto t0 = std::chrono::steady_clock::now();
    lx.run(c.clouds[k], planes[k], cv::Mat(), &out);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    lines += out.lines.size();
    for (const features::LineSegment3D& l : out.lines) {
      occluding += l.type == features::LineType::kOccluding;
      intersections += l.type == features::LineType::kIntersection;
    }
    benchmark::DoNotOptimize(out.lines.data());
  }
  const double n = double(std::max<size_t>(i, 1));
  state.counters["median_ms"] = median(ms);
  state.counters["lines"] = double(lines) / n;
  state.counters["occluding"] = double(occluding) / n;
  state.counters["intersections"] = double(intersections) / n;
  if (remember) lines_median_ms = median(ms);
  state.SetLabel(c.source);
}

void BM_LineExtractor_7Scenes(benchmark::State& state) { runLines(state, sevenScenes(), true); }
BENCHMARK(BM_LineExtractor_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_LineExtractor_Synthetic(benchmark::State& state) { runLines(state, synthetic(), false); }
BENCHMARK(BM_LineExtractor_Synthetic)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The peer: FastLineDetector (Lee et al. 2014) with its defaults on the grey
// image. It finds 2-D segments only: no depth, no 3-D fit, no covariance.
void BM_FastLineDetector_7Scenes(benchmark::State& state) {
  const Clouds& c = sevenScenes();
  if (c.grays.empty() || c.grays[0].empty()) {
    state.SkipWithError("no frames");
    return;
  }
  cv::Ptr<cv::ximgproc::FastLineDetector> fld = cv::ximgproc::createFastLineDetector();
  std::vector<cv::Vec4f> lines;
  std::vector<double> ms;
  size_t i = 0, count = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    fld->detect(c.grays[i++ % c.grays.size()], lines);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    count += lines.size();
  }
  state.counters["median_ms"] = median(ms);
  state.counters["lines"] = double(count) / double(std::max<size_t>(i, 1));
  if (lines_median_ms > 0) state.counters["ratio_to_facet"] = median(ms) / lines_median_ms;
  state.SetLabel(c.source);
}
BENCHMARK(BM_FastLineDetector_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Segment outlines (boundary polygons, holes, triangulation lifted onto the
// plane) of the precomputed segmentations. Counters: median_ms per frame,
// segments, and vertices and triangles per frame.
void runOutlines(benchmark::State& state, const Clouds& c) {
  if (c.clouds.empty()) {
    state.SkipWithError("no frames (FACET_DATA_DIR/7scenes-redkitchen-seq01 missing)");
    return;
  }
  const std::vector<features::PlaneSegmentation>& planes = planesOf(c);
  features::OutlineBuilder builder(c.K);
  std::vector<features::SegmentOutline> out;
  std::vector<double> ms;
  size_t i = 0, segments = 0, vertices = 0, triangles = 0;
  for (auto _ : state) {
    const size_t k = i++ % c.clouds.size();
    const auto t0 = std::chrono::steady_clock::now();
    builder.run(planes[k], &out);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    segments += out.size();
    for (const features::SegmentOutline& o : out)
      vertices += o.vertices_camera_m.size(), triangles += o.triangles.size() / 3;
    benchmark::DoNotOptimize(out.data());
  }
  const double n = double(std::max<size_t>(i, 1));
  state.counters["median_ms"] = median(ms);
  state.counters["segments"] = double(segments) / n;
  state.counters["vertices"] = double(vertices) / n;
  state.counters["triangles"] = double(triangles) / n;
  state.SetLabel(c.source);
}

void BM_OutlineBuilder_7Scenes(benchmark::State& state) { runOutlines(state, sevenScenes()); }
BENCHMARK(BM_OutlineBuilder_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_OutlineBuilder_Synthetic(benchmark::State& state) { runOutlines(state, synthetic()); }
BENCHMARK(BM_OutlineBuilder_Synthetic)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The whole per-frame geometric extraction: planes, then lines.
void runPlanesAndLines(benchmark::State& state, const Clouds& c) {
  if (c.clouds.empty()) {
    state.SkipWithError("no frames (FACET_DATA_DIR/7scenes-redkitchen-seq01 missing)");
    return;
  }
  features::PlaneSegmenter seg(c.K);
  features::LineExtractor lx(c.K);
  features::PlaneSegmentation planes;
  features::LineSet out;
  std::vector<double> ms;
  size_t i = 0, lines = 0, segments = 0;
  for (auto _ : state) {
    const size_t k = i++ % c.clouds.size();
    const OrganizedCloud& cloud = c.clouds[k];
    const auto t0 = std::chrono::steady_clock::now();
    seg.run(cloud, c.colours[k], &planes);
    lx.run(cloud, planes, cv::Mat(), &out);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    lines += out.lines.size();
    segments += planes.segments.size();
  }
  const double n = double(std::max<size_t>(i, 1));
  state.counters["median_ms"] = median(ms);
  state.counters["lines"] = double(lines) / n;
  state.counters["segments"] = double(segments) / n;
  state.SetLabel(c.source);
}

void BM_PlanesAndLines_7Scenes(benchmark::State& state) { runPlanesAndLines(state, sevenScenes()); }
BENCHMARK(BM_PlanesAndLines_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_PlanesAndLines_Synthetic(benchmark::State& state) { runPlanesAndLines(state, synthetic()); }
BENCHMARK(BM_PlanesAndLines_Synthetic)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The whole extraction as `facet features` runs it: FeatureExtractor =
// planes, outlines (boundary polygons + triangulation), lines; the bar of
// <= 10 ms is for this. Counters: median of the whole and of each stage.
void runExtractor(benchmark::State& state, const Clouds& c, int threads = 1) {
  if (c.clouds.empty()) {
    state.SkipWithError("no frames (FACET_DATA_DIR/7scenes-redkitchen-seq01 missing)");
    return;
  }
  features::FeatureExtractorOptions options;
  options.threads = threads;
  features::FeatureExtractor ex(c.K, options);
  features::FrameFeatures f;
  std::vector<double> ms, planes_ms, outlines_ms, lines_ms;
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % c.clouds.size();
    const OrganizedCloud& cloud = c.clouds[k];
    const auto t0 = std::chrono::steady_clock::now();
    ex.run(cloud, c.colours[k], &f);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    planes_ms.push_back(f.planes_ms), outlines_ms.push_back(f.outlines_ms), lines_ms.push_back(f.lines_ms);
  }
  state.counters["median_ms"] = median(ms);
  state.counters["planes_ms"] = median(planes_ms);
  state.counters["outlines_ms"] = median(outlines_ms);
  state.counters["lines_ms"] = median(lines_ms);
  state.SetLabel(c.source);
}

void BM_FeatureExtractor_7Scenes(benchmark::State& state) { runExtractor(state, sevenScenes()); }
BENCHMARK(BM_FeatureExtractor_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_FeatureExtractor_Synthetic(benchmark::State& state) { runExtractor(state, synthetic()); }
BENCHMARK(BM_FeatureExtractor_Synthetic)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Both cores: the outlines beside the lines (extract.threads = 2). Wall time.
void BM_FeatureExtractor2Threads_7Scenes(benchmark::State& state) { runExtractor(state, sevenScenes(), 2); }
BENCHMARK(BM_FeatureExtractor2Threads_7Scenes)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

}  // namespace
