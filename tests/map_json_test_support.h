// Sample maps for tests/map_json_test.cpp, with every field of every struct
// set to a value other than its default (so a reader that drops a field
// fails); the comparison is map_samples.h's.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <string>

#include "core/recognition/local_model.h"
#include "maps/map_json.h"
#include "map_samples.h"

namespace facet::test::map_json {

using maps::readMapJson;
using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;

inline Map fromJson(const std::string& text, const std::string& name = "test.json") {
  std::istringstream in(text);
  return readMapJson(in, name);
}

using test::randomHistogram;
using test::randomMatrix;  // not symmetric: the JSON keeps all 9 entries
using test::randomPose;

inline Eigen::Vector3f randomPoint(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-2, 2);
  return {u(rng), u(rng), 2.f + u(rng)};
}

inline ModelSurface randomSurface(std::mt19937& rng, int samples, int outline_vertices) {
  std::uniform_real_distribution<double> u(-1, 1);
  ModelSurface s;
  s.R_model_surface = randomPose(rng).linear();
  s.n = s.R_model_surface.col(2);
  s.centroid_m = Eigen::Vector3d(u(rng), u(rng), 2 + u(rng));
  s.rho_m = -std::abs(s.n.dot(s.centroid_m)) - 0.1;
  s.cov_s1_s2_rho = randomMatrix(rng) * 1e-4;
  s.cov_s1_s2_rho(0, 1) = 4.9406564584124654e-324;                        // the smallest subnormal
  s.extent_m = Eigen::Vector4d(-0.7 * std::abs(u(rng)), 0.9, -0.0, 0.1);  // -0.0 keeps its sign
  s.pixel_count = int(rng() % 100000) + 1;
  s.area_m2 = 1.5 * std::abs(u(rng)) + 1e-3;
  s.informativeness = std::abs(u(rng)) * 1e-3 + 1e-300;
  s.descriptor = randomHistogram(rng);
  for (int k = 0; k < samples; ++k) s.samples_m.push_back(randomPoint(rng));
  for (int k = 0; k < outline_vertices; ++k) s.outline_m.push_back(randomPoint(rng));
  for (int k = 0; k + 2 < outline_vertices; ++k)  // a fan
    s.outline_triangles.insert(s.outline_triangles.end(), {0u, uint32_t(k + 1), uint32_t(k + 2)});
  s.mean_rgb = Eigen::Vector3f(0.1f, 0.55f, 1.f / 3);
  s.ignored = rng() % 2 == 0;
  s.label = "surface " + std::to_string(rng() % 100);
  return s;
}

inline ModelLine randomLine(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2, 2);
  ModelLine l;
  l.p0_m = Eigen::Vector3d(u(rng), u(rng), 3 + u(rng));
  l.p1_m = Eigen::Vector3d(u(rng), u(rng), 3 + u(rng));
  l.direction = (l.p1_m - l.p0_m).normalized();
  l.length_m = (l.p1_m - l.p0_m).norm();
  l.cov_p0_m2 = randomMatrix(rng) * 1e-6;
  l.cov_p1_m2 = randomMatrix(rng) * 1e308;
  l.type = int(rng() % 3);
  l.support_px = int(rng() % 900) + 1;
  l.ignored = rng() % 2 == 0;
  l.label = "line ✓";
  return l;
}

// `models` local models; model m has m + 1 sources, 2 + m surfaces (the last
// without a histogram; surface 0 with a 4-vertex outline), 2 + m lines and a
// thumbnail of 5 + m bytes (every base64 padding case within three models).
inline Map fullMap(int models, uint32_t seed = 7) {
  std::mt19937 rng(seed);
  Map map;
  map.camera = {320, 240, 262.5 + 1e-9, 263.0 / 3, 159.75, 119.25};
  map.descriptor = "HSV16S";
  map.source = "/data/7-scenes/chess/seq-01";
  map.poses_known = false;  // not the default, so a reader that drops it fails
  map.params = {{"planes.min_pixels", 300}, {"lines.min_length_m", 0.1}, {"descriptors.max_samples", -1e-300}};
  for (int m = 0; m < models; ++m) {
    LocalModel lm;
    lm.id = m;  // checkMap() in this branch: the id is the index
    lm.name = "frame-" + std::to_string(57 + 10 * m);
    lm.T_map_model = randomPose(rng);
    for (int s = 0; s <= m; ++s) {
      lm.source_frames.push_back("frame-" + std::to_string(57 + 10 * m + s));
      lm.T_model_source.push_back(s == 0 ? Eigen::Isometry3d::Identity() : randomPose(rng));
    }
    lm.notes = "notes of model " + std::to_string(m) + "\nsecond line";
    lm.tags = {"kitchen", "tag " + std::to_string(m)};
    lm.edited_utc = "2026-12-18T14:27:42Z";
    lm.gravity = Eigen::Vector3d(0.1, 0.9, 0.3 + m).normalized();
    for (int k = 0; k < 2 + m; ++k) lm.surfaces.push_back(randomSurface(rng, k % 4, k == 0 ? 4 : k % 3 + 3));
    lm.surfaces.back().descriptor = {};  // a surface without a histogram
    for (int k = 0; k < 2 + m; ++k) lm.lines.push_back(randomLine(rng));
    // A JPEG's start of image (FF D8 FF; checkMap() wants it), then noise.
    lm.thumbnail_jpeg = {0xFF, 0xD8, 0xFF};
    for (int b = 3; b < 5 + m; ++b) lm.thumbnail_jpeg.push_back(uint8_t(rng()));
    map.models.push_back(std::move(lm));
  }
  return map;
}

// One model, one surface, one line, one source: small enough to cut at every byte.
inline Map smallMap() {
  Map map = fullMap(1, 3);
  map.models[0].surfaces.resize(1);
  map.models[0].lines.resize(1);
  map.models[0].surfaces[0].descriptor = {{2, 5, 40}, {0.25f, 0.5f, 0.25f}, 12};
  return map;
}

// The size of a map built from a recording at the default limits, roughly:
// 30 surfaces (16 free-space samples, a 60-vertex outline, ~16 of 48 cells),
// 50 lines, an 8 KB thumbnail.
inline Map realisticMap(int models) {
  std::mt19937 rng(1);
  Map map = fullMap(0);
  for (int m = 0; m < models; ++m) {
    LocalModel lm;
    lm.id = m;
    lm.name = "frame-" + std::to_string(m);
    lm.T_map_model = randomPose(rng);
    lm.source_frames = {lm.name};
    lm.T_model_source = {Eigen::Isometry3d::Identity()};
    for (int k = 0; k < 30; ++k) lm.surfaces.push_back(randomSurface(rng, 16, 60));
    for (int k = 0; k < 50; ++k) lm.lines.push_back(randomLine(rng));
    lm.thumbnail_jpeg.resize(8192);
    for (uint8_t& b : lm.thumbnail_jpeg) b = uint8_t(rng());
    lm.thumbnail_jpeg[0] = 0xFF, lm.thumbnail_jpeg[1] = 0xD8, lm.thumbnail_jpeg[2] = 0xFF;
    map.models.push_back(std::move(lm));
  }
  return map;
}

// Without the fields the binary map file (maps/map_file.h, format version 1
// in this branch) does not store: tags, edit time, flags, labels, outlines,
// colours and thumbnails.
inline Map binaryRepresentable(Map map) {
  for (LocalModel& lm : map.models) {
    lm.tags.clear();
    lm.edited_utc.clear();
    lm.thumbnail_jpeg.clear();
    for (ModelSurface& s : lm.surfaces) {
      s.outline_m.clear();
      s.outline_triangles.clear();
      s.mean_rgb.setZero();
      s.ignored = false;
      s.label.clear();
    }
    for (ModelLine& l : lm.lines) l.ignored = false, l.label.clear();
  }
  return map;
}

// The bit-exact comparison is the map file tests' (map_samples.h).
using test::expectSameLine;
using test::expectSameMap;
using test::expectSameSurface;
using test::sameBits;
using test::sameBitsAll;

}  // namespace facet::test::map_json
