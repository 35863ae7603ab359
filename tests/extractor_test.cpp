// The whole per-frame extraction on real data (7-Scenes, ICL-NUIM): what a
// user of `facet features` relies on -- one segment per physical surface,
// an outline per segment, both kinds of line, and a JSON that says the same.
// Debugging: FACET_EXTRACT_DEBUG=1 lists each split pair;
// FACET_PLANES_SET="planes.fine_cell_size_px=8" runs with those registry values
// (options_from_env.h).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/descriptors/describer.h"
#include "core/features/extractor.h"
#include "core/features/overlay.h"
#include "core/recording.h"
#include "maps/features_json.h"
#include "options_from_env.h"
#include "test_support.h"

using namespace facet;
using namespace facet::features;
namespace fs = std::filesystem;

namespace {

// Pairs of segments that are one physical plane split in two: adjacent in
// the label image (>= 30 shared boundary pixels), normals within 3 deg and
// each one's centroid within 2 cm (+ 1.5 sigma_z) of the other's plane.
int splitSurfaces(const PlaneSegmentation& seg) {
  const int S = int(seg.segments.size());
  std::vector<int> shared(size_t(S) * size_t(S), 0);
  const cv::Mat& L = seg.labels;
  for (int v = 0; v + 1 < L.rows; ++v)
    for (int u = 0; u + 1 < L.cols; ++u) {
      const int a = L.at<int32_t>(v, u);
      for (const int b : {L.at<int32_t>(v, u + 1), L.at<int32_t>(v + 1, u)})
        if (a >= 0 && b >= 0 && a != b) ++shared[size_t(std::min(a, b)) * S + std::max(a, b)];
    }
  int split = 0;
  for (int a = 0; a < S; ++a)
    for (int b = a + 1; b < S; ++b) {
      if (shared[size_t(a) * S + b] < 30) continue;
      const PlaneSegment &pa = seg.segments[size_t(a)], &pb = seg.segments[size_t(b)];
      if (pa.n_camera.dot(pb.n_camera) < std::cos(3 * M_PI / 180)) continue;
      auto tol = [](const PlaneSegment& p) { return 0.02 + 1.5 * 0.0019 * p.centroid_camera_m.z() * p.centroid_camera_m.z(); };
      if (std::abs(pa.n_camera.dot(pb.centroid_camera_m) - pa.rho_m) < tol(pb) &&
          std::abs(pb.n_camera.dot(pa.centroid_camera_m) - pb.rho_m) < tol(pa)) {
        ++split;
        if (std::getenv("FACET_EXTRACT_DEBUG"))
          std::printf("    split: %d (%d px, z %.2f) | %d (%d px, z %.2f): %.2f deg, %.1f / %.1f mm, %d shared\n", a,
                      pa.pixel_count, pa.centroid_camera_m.z(), b, pb.pixel_count, pb.centroid_camera_m.z(),
                      std::acos(std::min(1.0, pa.n_camera.dot(pb.n_camera))) * 180 / M_PI,
                      1e3 * std::abs(pa.n_camera.dot(pb.centroid_camera_m) - pa.rho_m),
                      1e3 * std::abs(pb.n_camera.dot(pa.centroid_camera_m) - pb.rho_m), shared[size_t(a) * S + b]);
      }
    }
  return split;
}

struct Tally {
  int frames = 0, planes = 0, split = 0, occluding = 0, intersection = 0, outlines_ok = 0;
};

Tally extract(const std::string& rel, int count, int step) {
  Tally r;
  const fs::path dir = test::dataDir() / rel;
  if (!fs::exists(dir)) return r;
  auto rec = openRecording(dir);
  const BackProjector bp(rec->calibration());
  const FeatureExtractorOptions opt = test::featureOptionsFromEnv();  // the defaults, or FACET_PLANES_SET's
  FeatureExtractor ex(rec->calibration().depth, opt);
  OrganizedCloud cloud;
  FrameFeatures f;
  for (int i = 0; i < count && size_t(i * step) < rec->size(); ++i) {
    const Frame frame = rec->load(size_t(i * step));
    bp.run(frame.depth_raw, &cloud);
    ex.run(cloud, frame.color_registered, &f);
    ++r.frames;
    r.planes += int(f.planes.segments.size());
    const int split = splitSurfaces(f.planes);
    if (split > 0) std::printf("  %s frame %d: %d split surfaces\n", rel.c_str(), i * step, split);
    r.split += split;
    for (const LineSegment3D& l : f.lines.lines) {
      r.occluding += l.type == LineType::kOccluding;
      r.intersection += l.type == LineType::kIntersection;
    }
    EXPECT_EQ(f.outlines.size(), f.planes.segments.size());
    for (size_t k = 0; k < f.outlines.size() && k < f.planes.segments.size(); ++k)
      r.outlines_ok += !f.outlines[k].triangles.empty() && f.outlines[k].outer_px.size() >= 3;
  }
  std::printf("%s: %d frames, %.1f planes/frame, %d split surfaces, %d/%d outlines with triangles, "
              "%d occluding + %d intersection lines\n",
              rel.c_str(), r.frames, double(r.planes) / std::max(r.frames, 1), r.split, r.outlines_ok, r.planes,
              r.occluding, r.intersection);
  return r;
}

}  // namespace

TEST(FeatureExtractor, SevenScenesSurfacesAreOneSegmentEach) {
  const Tally r = extract("7scenes-redkitchen-seq01", 10, 100);
  if (r.frames == 0) GTEST_SKIP() << "7-Scenes redkitchen is absent";
  // A "split surface" is a pair of touching segments within 3 deg and 2 cm
  // (+ 1.5 sigma_z) of one plane: mostly one wall, floor or cabinet front in
  // two, though a few are real steps of 1-2 cm (a door in its frame).
  // Measured 25 over these 10 frames (2.5 per frame among 53 segments); the
  // bound holds that, so a regression shows. Real 7-Scenes depth has
  // low-frequency distortion beyond the noise model, which is what splits them.
  EXPECT_LE(r.split, r.frames * 5 / 2);
  EXPECT_GE(r.outlines_ok, r.planes * 95 / 100);
  EXPECT_GT(r.occluding, r.frames * 5);
  EXPECT_GT(r.intersection, r.frames * 3);
}

TEST(FeatureExtractor, IclNuimSurfacesAreOneSegmentEach) {
  const Tally r = extract("icl-nuim-livingroom1", 10, 20);
  if (r.frames == 0) GTEST_SKIP() << "ICL-NUIM livingroom1 is absent";
  // Measured 14 over these 10 frames (1.4 per frame among 33 segments; 11
  // before the robust refit and the see-through rule, which moved planes by
  // fractions of a degree and keep two curtain folds apart). Several are
  // pictures 2.5 cm proud of their wall, within this loose test.
  EXPECT_LE(r.split, r.frames * 2);
  EXPECT_GE(r.outlines_ok, r.planes * 95 / 100);
  EXPECT_GT(r.occluding, r.frames * 5);
  EXPECT_GT(r.intersection, r.frames * 2);
}

TEST(FeatureExtractor, JsonAndOverlaySayWhatWasFound) {
  const fs::path dir = test::dataDir() / "icl-nuim-livingroom1";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent";
  auto rec = openRecording(dir);
  const BackProjector bp(rec->calibration());
  const FeatureExtractorOptions opt = test::featureOptionsFromEnv();  // the defaults, or FACET_PLANES_SET's
  FeatureExtractor ex(rec->calibration().depth, opt);
  OrganizedCloud cloud;
  FrameFeatures f;
  const Frame frame = rec->load(0);
  bp.run(frame.depth_raw, &cloud);
  ex.run(cloud, cv::Mat(), &f);
  ASSERT_FALSE(f.planes.segments.empty());
  ASSERT_FALSE(f.lines.lines.empty());
  const nlohmann::json j = nlohmann::json::parse(maps::featuresToJson(f, {dir.string(), 0, "f0"}));
  ASSERT_EQ(j["planes"].size(), f.planes.segments.size());
  ASSERT_EQ(j["lines"].size(), f.lines.lines.size());
  EXPECT_NEAR(j["planes"][0]["rho_m"].get<double>(), f.planes.segments[0].rho_m, 1e-9);
  EXPECT_EQ(j["planes"][0]["outline"]["triangles"].size(), f.outlines[0].triangles.size());
  const std::string type = j["lines"][0]["type"];
  EXPECT_TRUE(type == "occluding" || type == "intersection" || type == "colour") << type;
  // With descriptors: each plane carries its normalised histograms by name.
  descriptors::SurfaceDescriber describer(descriptors::parseDescriptorList("HSV16S,LBP-RIU-8"));
  descriptors::FrameDescriptors d;
  describer.run(f.planes.labels, int(f.planes.segments.size()), frame.color_registered, frame.color_valid, &d);
  maps::FeaturesJsonInfo info{dir.string(), 0, "f0"};
  info.descriptors = &d;
  const nlohmann::json jd = nlohmann::json::parse(maps::featuresToJson(f, info));
  const auto& h = jd["planes"][0]["descriptors"]["HSV16S"];
  ASSERT_EQ(h["cells"].size(), h["weights"].size());
  ASSERT_FALSE(h["cells"].empty());
  double sum = 0;
  for (const auto& w : h["weights"]) sum += w.get<double>();
  EXPECT_NEAR(sum, 1.0, 1e-4);
  EXPECT_GT(h["samples"].get<int>(), 100);
  EXPECT_TRUE(jd["planes"][0]["descriptors"].contains("LBP-RIU-8"));
  EXPECT_FALSE(j["planes"][0].contains("descriptors"));  // only when asked
  const cv::Mat overlay = drawFeatureOverlay(frame.color_registered, f, "f0");
  EXPECT_EQ(overlay.cols, 2 * frame.depth_raw.cols);
  EXPECT_EQ(overlay.rows, frame.depth_raw.rows);
  // The segments panel is mostly coloured (ICL frame 0 is nearly all planar).
  cv::Mat right = overlay(cv::Rect(frame.depth_raw.cols, 0, frame.depth_raw.cols, frame.depth_raw.rows)), grey;
  cv::cvtColor(right, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey), grey.total() / 2);
}

TEST(FeatureExtractor, TwoThreadsGiveTheSameFeatures) {
  const fs::path dir = test::dataDir() / "icl-nuim-livingroom1";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent";
  auto rec = openRecording(dir);
  const BackProjector bp(rec->calibration());
  FeatureExtractorOptions two;
  two.threads = 2;
  FeatureExtractor ex1(rec->calibration().depth), ex2(rec->calibration().depth, two);
  OrganizedCloud cloud;
  FrameFeatures a, b;
  for (size_t i : {size_t(0), size_t(100)}) {
    const Frame frame = rec->load(i);
    bp.run(frame.depth_raw, &cloud);
    ex1.run(cloud, frame.color_registered, &a);
    ex2.run(cloud, frame.color_registered, &b);
    ASSERT_EQ(a.planes.segments.size(), b.planes.segments.size());
    ASSERT_EQ(a.outlines.size(), b.outlines.size());
    for (size_t k = 0; k < a.outlines.size(); ++k) EXPECT_EQ(a.outlines[k].triangles, b.outlines[k].triangles);
    ASSERT_EQ(a.lines.lines.size(), b.lines.lines.size());
    for (size_t k = 0; k < a.lines.lines.size(); ++k)
      EXPECT_EQ(a.lines.lines[k].p0_camera_m, b.lines.lines[k].p0_camera_m);
  }
}
