// Sample maps for the map file and map database tests: random but
// deterministic values in every field (subnormals, -0.0, UTF-8, flags), and
// a bit-exact comparison of two maps.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "core/recognition/local_model.h"

namespace facet::test {

using recognition::LocalModel;
using recognition::Map;
using recognition::ModelLine;
using recognition::ModelSurface;

// ------------------------------------------------------------ test maps

inline Eigen::Isometry3d randomPose(std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 3;
  return T;
}

inline Eigen::Matrix3d randomMatrix(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = u(rng);
  return m;
}

// Descriptor HSV16S: 48 cells, about one in `every` of them set.
inline descriptors::Histogram randomHistogram(std::mt19937& rng, int every = 3) {
  descriptors::Histogram h;
  std::uniform_real_distribution<float> w(0.01f, 1.f);
  float sum = 0;
  for (uint32_t c = 0; c < 48; ++c)
    if (rng() % uint32_t(every) == 0) h.cells.push_back(c), h.weights.push_back(w(rng)), sum += h.weights.back();
  for (float& v : h.weights) v /= sum;
  h.samples = int(rng() % 5000) + 1;
  return h;
}

inline ModelSurface randomSurface(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  ModelSurface s;
  s.R_model_surface = randomPose(rng).linear();
  s.n = s.R_model_surface.col(2);
  s.centroid_m = Eigen::Vector3d(u(rng), u(rng), 2 + u(rng));
  s.rho_m = -std::abs(s.n.dot(s.centroid_m)) - 0.1;
  s.cov_s1_s2_rho = randomMatrix(rng) * 1e-4;
  s.cov_s1_s2_rho(0, 1) = 4.9406564584124654e-324;                        // the smallest subnormal
  s.extent_m = Eigen::Vector4d(-0.7 * std::abs(u(rng)), 0.9, -0.0, 0.1);  // -0.0 keeps its sign
  s.pixel_count = int(rng() % 100000);
  s.area_m2 = 1.5 * std::abs(u(rng));
  s.informativeness = std::abs(u(rng)) * 1e-3;
  s.descriptor = randomHistogram(rng);
  for (int k = 0; k < int(rng() % 5); ++k) s.samples_m.push_back(Eigen::Vector3f(float(u(rng)), float(u(rng)), 2.f));
  const int vertices = 3 + int(rng() % 6);
  for (int k = 0; k < vertices; ++k) s.outline_m.push_back(Eigen::Vector3f(float(u(rng)), float(u(rng)), -0.f));
  for (int k = 0; k + 2 < vertices; ++k) s.outline_triangles.insert(s.outline_triangles.end(), {0u, uint32_t(k + 1), uint32_t(k + 2)});
  s.mean_rgb = Eigen::Vector3f(float(std::abs(u(rng))), 1.f, 0.f);
  s.ignored = rng() % 2 == 0;
  if (rng() % 2 == 0) s.label = "Tür ✓";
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
  l.support_px = int(rng() % 900);
  l.ignored = rng() % 3 == 0;
  if (rng() % 2 == 0) l.label = "edge";
  return l;
}

inline Map randomMap(int models, uint32_t seed = 7) {
  std::mt19937 rng(seed);
  Map map;
  map.camera = {320, 240, 262.5 + 1e-9, 263.0 / 3, 159.75, 119.25};
  map.descriptor = "HSV16S";
  map.source = "/data/7-scenes/chess/seq-01";
  map.poses_known = false;  // not the default, so a reader that drops it fails
  map.params = {
      {"planes.min_pixels", 300}, {"lines.min_length_m", 0.1}, {"descriptors.max_samples", -1e-300}};
  for (int m = 0; m < models; ++m) {
    LocalModel lm;
    lm.id = m;
    lm.name = "frame-" + std::to_string(57 + 10 * m);
    lm.T_map_model = randomPose(rng);
    for (int s = 0; s <= m; ++s) {
      lm.source_frames.push_back("frame-" + std::to_string(57 + 10 * m + s));
      lm.T_model_source.push_back(s == 0 ? Eigen::Isometry3d::Identity() : randomPose(rng));
    }
    lm.notes = m == 1 ? "Küche – Fenster links\nzweite Zeile ✓" : "";
    if (m >= 1) {
      lm.tags = {"kitchen", "Fenster ✓"};
      lm.edited_utc = "2026-12-18T14:20:0" + std::to_string(m) + "Z";
      lm.thumbnail_jpeg = {0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x10, uint8_t(m), 0xFF, 0xD9};
    }
    if (m == 0) lm.gravity = Eigen::Vector3d(0.1, 0.9, 0.3).normalized();
    for (int k = 0; k < 2 + m; ++k) lm.surfaces.push_back(randomSurface(rng));
    lm.surfaces.back().descriptor = {};  // a surface without a histogram
    for (int k = 0; k < 1 + 2 * m; ++k) lm.lines.push_back(randomLine(rng));
    map.models.push_back(std::move(lm));
  }
  return map;
}

// One model, one surface, one line, one source: small enough to cut at every byte.
inline Map smallMap() {
  Map map = randomMap(1, 3);
  map.models[0].surfaces.resize(1);
  map.models[0].lines.resize(1);
  map.models[0].surfaces[0].descriptor = {{2, 5, 40}, {0.25f, 0.5f, 0.25f}, 12};
  return map;
}

// A square 2 m plane segment (normal n, centroid c) with a small, plausible
// covariance: for hand-made maps whose planes must fuse and match.
inline ModelSurface planeSurface(const Eigen::Vector3d& n, const Eigen::Vector3d& c) {
  ModelSurface s;
  s.n = n.normalized();
  s.centroid_m = c;
  s.rho_m = s.n.dot(c);
  const Eigen::Vector3d x = s.n.unitOrthogonal();
  s.R_model_surface.col(0) = x;
  s.R_model_surface.col(1) = s.n.cross(x);
  s.R_model_surface.col(2) = s.n;
  s.cov_s1_s2_rho = Eigen::Vector3d(1e-5, 1e-5, 1e-6).asDiagonal();
  s.extent_m = Eigen::Vector4d(-1, 1, -1, 1);
  s.pixel_count = 20000;
  s.area_m2 = 4;
  return s;
}

// ------------------------------------------------------------ comparison

inline bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
inline bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename A>
::testing::AssertionResult sameBitsAll(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<A>& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!sameBits(a.derived().data()[i], b.derived().data()[i]))
      return ::testing::AssertionFailure()
             << "coefficient " << i << ": " << a.derived().data()[i] << " vs " << b.derived().data()[i];
  return ::testing::AssertionSuccess();
}

inline void expectSameSurface(const ModelSurface& a, const ModelSurface& b) {
  EXPECT_TRUE(sameBitsAll(a.n, b.n));
  EXPECT_TRUE(sameBits(a.rho_m, b.rho_m));
  EXPECT_TRUE(sameBitsAll(a.centroid_m, b.centroid_m));
  EXPECT_TRUE(sameBitsAll(a.R_model_surface, b.R_model_surface));
  EXPECT_TRUE(sameBitsAll(a.cov_s1_s2_rho, b.cov_s1_s2_rho));
  EXPECT_TRUE(sameBitsAll(a.extent_m, b.extent_m));
  EXPECT_EQ(a.pixel_count, b.pixel_count);
  EXPECT_TRUE(sameBits(a.area_m2, b.area_m2));
  EXPECT_TRUE(sameBits(a.informativeness, b.informativeness));
  EXPECT_EQ(a.descriptor.cells, b.descriptor.cells);
  ASSERT_EQ(a.descriptor.weights.size(), b.descriptor.weights.size());
  for (size_t i = 0; i < a.descriptor.weights.size(); ++i)
    EXPECT_EQ(0, std::memcmp(&a.descriptor.weights[i], &b.descriptor.weights[i], sizeof(float))) << "weight " << i;
  EXPECT_EQ(a.descriptor.samples, b.descriptor.samples);
  ASSERT_EQ(a.samples_m.size(), b.samples_m.size());
  for (size_t i = 0; i < a.samples_m.size(); ++i)
    EXPECT_EQ(0, std::memcmp(a.samples_m[i].data(), b.samples_m[i].data(), 3 * sizeof(float))) << "sample " << i;
  ASSERT_EQ(a.outline_m.size(), b.outline_m.size());
  for (size_t i = 0; i < a.outline_m.size(); ++i)
    EXPECT_EQ(0, std::memcmp(a.outline_m[i].data(), b.outline_m[i].data(), 3 * sizeof(float))) << "vertex " << i;
  EXPECT_EQ(a.outline_triangles, b.outline_triangles);
  EXPECT_EQ(0, std::memcmp(a.mean_rgb.data(), b.mean_rgb.data(), 3 * sizeof(float)));
  EXPECT_EQ(a.ignored, b.ignored);
  EXPECT_EQ(a.label, b.label);
}

inline void expectSameLine(const ModelLine& a, const ModelLine& b) {
  EXPECT_TRUE(sameBitsAll(a.p0_m, b.p0_m));
  EXPECT_TRUE(sameBitsAll(a.p1_m, b.p1_m));
  EXPECT_TRUE(sameBitsAll(a.direction, b.direction));
  EXPECT_TRUE(sameBits(a.length_m, b.length_m));
  EXPECT_TRUE(sameBitsAll(a.cov_p0_m2, b.cov_p0_m2));
  EXPECT_TRUE(sameBitsAll(a.cov_p1_m2, b.cov_p1_m2));
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.support_px, b.support_px);
  EXPECT_EQ(a.ignored, b.ignored);
  EXPECT_EQ(a.label, b.label);
}

inline void expectSameMap(const Map& a, const Map& b) {
  EXPECT_EQ(a.camera.width, b.camera.width);
  EXPECT_EQ(a.camera.height, b.camera.height);
  EXPECT_TRUE(sameBits(a.camera.fx, b.camera.fx));
  EXPECT_TRUE(sameBits(a.camera.fy, b.camera.fy));
  EXPECT_TRUE(sameBits(a.camera.cx, b.camera.cx));
  EXPECT_TRUE(sameBits(a.camera.cy, b.camera.cy));
  EXPECT_EQ(a.descriptor, b.descriptor);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.poses_known, b.poses_known);
  ASSERT_EQ(a.params.size(), b.params.size());
  for (size_t i = 0; i < a.params.size(); ++i) {
    EXPECT_EQ(a.params[i].first, b.params[i].first);
    EXPECT_TRUE(sameBits(a.params[i].second, b.params[i].second)) << a.params[i].first;
  }
  ASSERT_EQ(a.models.size(), b.models.size());
  for (size_t m = 0; m < a.models.size(); ++m) {
    SCOPED_TRACE("local model " + std::to_string(m));
    const LocalModel &x = a.models[m], &y = b.models[m];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.name, y.name);
    EXPECT_TRUE(sameBitsAll(x.T_map_model.matrix(), y.T_map_model.matrix()));
    EXPECT_EQ(x.source_frames, y.source_frames);
    ASSERT_EQ(x.T_model_source.size(), y.T_model_source.size());
    for (size_t s = 0; s < x.T_model_source.size(); ++s)
      EXPECT_TRUE(sameBitsAll(x.T_model_source[s].matrix(), y.T_model_source[s].matrix())) << "source " << s;
    EXPECT_EQ(x.notes, y.notes);
    EXPECT_EQ(x.tags, y.tags);
    EXPECT_EQ(x.edited_utc, y.edited_utc);
    EXPECT_EQ(x.thumbnail_jpeg, y.thumbnail_jpeg);
    EXPECT_TRUE(sameBitsAll(x.gravity, y.gravity));
    ASSERT_EQ(x.surfaces.size(), y.surfaces.size());
    for (size_t k = 0; k < x.surfaces.size(); ++k) {
      SCOPED_TRACE("surface " + std::to_string(k));
      expectSameSurface(x.surfaces[k], y.surfaces[k]);
    }
    ASSERT_EQ(x.lines.size(), y.lines.size());
    for (size_t k = 0; k < x.lines.size(); ++k) {
      SCOPED_TRACE("line " + std::to_string(k));
      expectSameLine(x.lines[k], y.lines[k]);
    }
  }
}

}  // namespace facet::test
