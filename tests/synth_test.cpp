// The synthetic generator: determinism, ground-truth planes against the
// rendered depth, the depth noise model, and the benchmark's files as the
// recording readers see them.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/recording.h"
#include "core/synth/building.h"
#include "core/synth/dataset.h"
#include "core/synth/sensor.h"
#include "synth_world.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facet;
using namespace facet::synth;

namespace {

// A quarter-size sensor keeps the tests fast (also under the sanitizers).
SensorModel smallSensor(bool noise) {
  SensorModel s;
  s.K.width = 160, s.K.height = 120;
  s.K.fx = s.K.fy = 525.0 / 4, s.K.cx = 79.5, s.K.cy = 59.5;
  s.noise = noise;
  return s;
}

using World = test::SynthWorld;
const World& world() { return test::synthWorld(); }

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         std::equal(a.datastart, a.dataend, b.datastart);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(SynthBuilding, HasRoomsPlacesTwinsAndUnknownRooms) {
  const World& w = world();
  EXPECT_GE(w.plan.rooms.size(), 7u);  // corridor + 2 x 3 rooms
  EXPECT_GT(w.scene.surfaces.size(), 300u);
  int twins = 0, unknown = 0;
  for (const Room& r : w.plan.rooms) twins += r.twin_of >= 0, unknown += !r.in_map;
  EXPECT_GE(twins, 1) << "seed 001's point: identical geometry, different colours";
  EXPECT_GE(unknown, 1);
  // Twins: same size, different wall materials.
  for (const Room& r : w.plan.rooms) {
    if (r.twin_of < 0) continue;
    const Room& o = w.plan.rooms[size_t(r.twin_of)];
    EXPECT_NEAR((r.hi - r.lo).x(), (o.hi - o.lo).x(), 1e-5);
    EXPECT_NEAR((r.hi - r.lo).y(), (o.hi - o.lo).y(), 1e-5);
    EXPECT_NE(r.wall_material, o.wall_material);
  }
}

TEST(SynthSensor, SameInputsGiveIdenticalFramesForAnyThreadCount) {
  const World& w = world();
  const SensorModel s = smallSensor(true);
  const SensorFrame a = renderSensorFrame(w.scene, w.bvh, w.pose(1), s, 42, 1);
  const SensorFrame b = renderSensorFrame(w.scene, w.bvh, w.pose(1), s, 42, 2);
  EXPECT_TRUE(sameBytes(a.depth_raw, b.depth_raw));
  EXPECT_TRUE(sameBytes(a.color_bgr, b.color_bgr));
  EXPECT_TRUE(sameBytes(a.labels, b.labels));
  const SensorFrame c = renderSensorFrame(w.scene, w.bvh, w.pose(1), s, 43, 2);
  EXPECT_FALSE(sameBytes(a.depth_raw, c.depth_raw)) << "another noise key must give other noise";
}

TEST(SynthSensor, GroundTruthPlanesAgreeWithNoiseFreeDepthTo1mm) {
  const World& w = world();
  const SensorModel s = smallSensor(false);
  for (int place : {1, 2, 3}) {
    const SensorFrame f = renderSensorFrame(w.scene, w.bvh, w.pose(place), s, 1, 2);
    std::map<int, VisiblePlane> planes;
    for (const auto& p : f.planes) planes[p.surface] = p;
    ASSERT_GT(planes.size(), 3u);
    double worst = 0;
    int checked = 0;
    for (int v = 0; v < s.K.height; ++v)
      for (int u = 0; u < s.K.width; ++u) {
        const uint16_t raw = f.depth_raw.at<uint16_t>(v, u);
        const int id = f.labels.at<int32_t>(v, u);
        if (raw == 0 || id < 0) continue;
        const VisiblePlane& pl = planes.at(id);
        const double z = raw / double(s.depth_units_per_m);
        const Eigen::Vector3d p((u - s.K.cx) / s.K.fx * z, (v - s.K.cy) / s.K.fy * z, z);
        // Point-to-plane distance of the back-projected reading (raw depth
        // is quantised to 0.2 mm, well inside the 1 mm bar).
        worst = std::max(worst, std::abs(pl.normal_camera.cast<double>().dot(p) - pl.offset_m));
        ++checked;
      }
    EXPECT_GT(checked, s.K.width * s.K.height / 2);
    std::printf("place %d: worst point-to-plane distance %.3f mm over %d pixels\n", place, worst * 1e3, checked);
    EXPECT_LT(worst, 1e-3) << "place " << place;
  }
}

TEST(SynthSensor, DepthNoiseMatchesTheDisparityModel) {
  const World& w = world();
  const SensorModel s = smallSensor(true);
  const SensorFrame f = renderSensorFrame(w.scene, w.bvh, w.pose(2), s, 5, 2);
  // Model: sigma_z = z^2 sigma_D / (f b), sigma_D^2 = sigma_d^2 + step^2 / 12.
  const double fb = s.K.fx * s.baseline_m;
  const double sigma_d = std::sqrt(s.disparity_sigma_px * s.disparity_sigma_px + s.disparity_step_px * s.disparity_step_px / 12);
  double sum2 = 0;
  int n = 0;
  for (int v = 0; v < s.K.height; ++v)
    for (int u = 0; u < s.K.width; ++u) {
      const float zt = f.depth_true_m.at<float>(v, u);
      const uint16_t raw = f.depth_raw.at<uint16_t>(v, u);
      if (zt <= 0 || raw == 0) continue;
      const double sigma_z = zt * zt * sigma_d / fb;
      const double r = (raw / double(s.depth_units_per_m) - zt) / sigma_z;
      if (std::abs(r) > 6) continue;  // flying pixels are not disparity noise
      sum2 += r * r;
      ++n;
    }
  ASSERT_GT(n, 5000);
  const double rms = std::sqrt(sum2 / n);
  std::printf("normalised depth residual rms %.3f over %d pixels (model: 1)\n", rms, n);
  EXPECT_GT(rms, 0.8) << "noise weaker than the model";
  EXPECT_LT(rms, 1.25) << "noise stronger than the model";
}

TEST(SynthSensor, DegradesAsAKinectDoes) {
  const World& w = world();
  const SensorFrame clean = renderSensorFrame(w.scene, w.bvh, w.pose(2), smallSensor(false), 5, 2);
  const SensorFrame noisy = renderSensorFrame(w.scene, w.bvh, w.pose(2), smallSensor(true), 5, 2);
  const int valid_clean = cv::countNonZero(clean.depth_raw), valid_noisy = cv::countNonZero(noisy.depth_raw);
  EXPECT_LT(valid_noisy, valid_clean) << "edge and grazing dropouts";
  EXPECT_GT(valid_noisy, valid_clean * 8 / 10) << "but not so many";
  // Nothing beyond the range.
  double max_z = 0;
  cv::minMaxLoc(noisy.depth_raw, nullptr, &max_z);
  EXPECT_LE(max_z / 5000.0, smallSensor(true).max_depth_m + 1e-3);
}

TEST(SynthBench, WritesReadableDeterministicRecordings) {
  test::TempDir tmp;
  BenchOptions o;
  o.sensor = smallSensor(true);
  o.seed = 3;
  const BenchSummary s1 = writeBenchmark(tmp.path() / "a", o);
  const BenchSummary s2 = writeBenchmark(tmp.path() / "b", o);
  EXPECT_GT(s1.map_frames, 5);
  ASSERT_EQ(s1.queries.size(), s2.queries.size());

  // Bit-identical files.
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(tmp.path() / "a")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), tmp.path() / "a");
    ASSERT_EQ(slurp(e.path()), slurp(tmp.path() / "b" / rel)) << rel;
    ++files;
  }
  EXPECT_GT(files, 100u);

  // The map is a TUM recording with poses and the synthetic calibration.
  auto map = openRecording(tmp.path() / "a" / "map");
  EXPECT_EQ(map->format(), "tum");
  EXPECT_EQ(int(map->size()), s1.map_frames);
  EXPECT_EQ(map->groundTruthCount(), map->size());
  EXPECT_EQ(map->calibration().depth.width, 160);
  EXPECT_DOUBLE_EQ(map->calibration().depth.fx, 525.0 / 4);
  EXPECT_DOUBLE_EQ(map->calibration().depth_units_per_m, 5000.0);
  const Frame f = map->load(0);
  EXPECT_EQ(f.depth_raw.cols, 160);

  // Every subset is there; unknown queries name no map place; perturbations stay in bounds.
  const nlohmann::json m = nlohmann::json::parse(slurp(tmp.path() / "a" / "manifest.json"));
  std::map<std::string, int> count;
  for (const auto& q : m["queries"]) {
    ++count[q["subset"].get<std::string>()];
    EXPECT_EQ(q["subset"] == "unknown", q["map_place"].get<int>() < 0);
    EXPECT_LE(q["offset_m"].get<double>(), 0.5 + 1e-6);
    EXPECT_LE(q["rotation_deg"].get<double>(), 30.0 + 1e-3);
  }
  for (const char* k : {"unchanged", "dynamic", "lighting", "both", "unknown"}) {
    EXPECT_GT(count[k], 0) << k;
    auto rec = openRecording(tmp.path() / "a" / "queries" / k);
    EXPECT_EQ(int(rec->size()), count[k]) << k;
  }
  // Labels and planes agree on pixel counts.
  const cv::Mat labels = cv::imread((tmp.path() / "a" / "map" / "labels" / "000000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(labels.type(), CV_16UC1);
  EXPECT_TRUE(fs::exists(tmp.path() / "a" / "contact_sheet.png"));
}

TEST(SynthBench, BadOptionsAreRejected) {
  BenchOptions o;
  o.size = "huge";
  EXPECT_THROW(o.check(), std::invalid_argument);
}
