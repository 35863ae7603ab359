// Helpers shared by the recognition tests (local_model_test.cpp,
// recognition_test.cpp, recognition_7scenes_test.cpp): poses, a model
// surface from its plane, and what every RecognitionResult promises.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "core/recognition/local_model.h"
#include "core/recognition/recognizer.h"

namespace facet::rtest {

using namespace recognition;

constexpr double kDeg = M_PI / 180.0;

inline Eigen::Isometry3d pose(double angle_rad, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

inline double rotationDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDeg;
}

// A surface on the plane through `centroid` with normal `n`; S_F's x axis is
// `x_hint` made orthogonal to n, y = n x x.
inline ModelSurface makeSurface(const Eigen::Vector3d& n_in, const Eigen::Vector3d& centroid,
                                const Eigen::Vector3d& x_hint,
                                const Eigen::Vector4d& extent, int pixels,
                                const Eigen::Matrix3d& cov = Eigen::Vector3d(1e-5, 1e-5, 1e-5).asDiagonal()) {
  ModelSurface s;
  s.n = n_in.normalized();
  s.centroid_m = centroid;
  s.rho_m = s.n.dot(centroid);
  const Eigen::Vector3d x = (x_hint - s.n * s.n.dot(x_hint)).normalized();
  s.R_model_surface.col(0) = x;
  s.R_model_surface.col(1) = s.n.cross(x);
  s.R_model_surface.col(2) = s.n;
  s.cov_s1_s2_rho = cov;
  s.extent_m = extent;
  s.pixel_count = pixels;
  s.area_m2 = (extent[1] - extent[0]) * (extent[3] - extent[2]);
  return s;
}

// The place test, written out independently of the recogniser: the pose lies
// within place_radius_m + place_slack_m and place_angle_deg (optical axes) of
// one of local model k's images (its own frame when it records none).
inline bool insidePlaceOf(const Map& map, size_t k, const Eigen::Isometry3d& T_map_query, const RecognizerOptions& o) {
  const LocalModel& m = map.models[k];
  std::vector<Eigen::Isometry3d> T_map_sources;
  if (m.T_model_source.empty()) T_map_sources.push_back(m.T_map_model);
  for (const auto& T_model_source : m.T_model_source) T_map_sources.push_back(m.T_map_model * T_model_source);
  for (const Eigen::Isometry3d& T_map_source : T_map_sources) {
    const Eigen::Vector3d d = T_map_query.translation() - T_map_source.translation();
    const Eigen::Vector3d z_source = T_map_source.linear().col(2), z_query = T_map_query.linear().col(2);
    const double axis_deg = std::acos(std::clamp(z_source.dot(z_query), -1.0, 1.0)) * 180 / M_PI;
    if ((o.place_radius_m <= 0 || d.norm() <= o.place_radius_m + o.place_slack_m) &&
        (o.place_angle_deg <= 0 || axis_deg <= o.place_angle_deg))
      return true;
  }
  return false;
}

// What every RecognitionResult promises.
inline void checkInvariants(const RecognitionResult& r, const Map& map, const LocalModel& query,
                            const RecognizerOptions& o, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_FALSE(r.decision.empty());
  EXPECT_LE(int(r.ranked.size()), o.keep_top);
  double sum = 0;
  for (size_t k = 0; k < r.ranked.size(); ++k) {
    const Hypothesis& h = r.ranked[k];
    if (k > 0) {
      EXPECT_GE(r.ranked[k - 1].score + r.ranked[k - 1].log_prior, h.score + h.log_prior)
          << "ranked by score + log prior, rank " << k;
    }
    // The place test: the hypothesis's own local model, or any when the map has poses.
    const Eigen::Isometry3d T_map_query = map.models[size_t(h.model)].T_map_model * h.T_model_query;
    bool inside = insidePlaceOf(map, size_t(h.model), T_map_query, o);
    for (size_t j = 0; j < map.models.size() && map.poses_known && !inside; ++j)
      inside = insidePlaceOf(map, j, T_map_query, o);
    EXPECT_EQ(h.in_place, inside) << "place test, rank " << k;
    // The prior: 0 inside a place, -place_margin_nats outside.
    EXPECT_EQ(h.log_prior, h.in_place ? 0.0 : -o.place_margin_nats);
    if (k == 0 && !h.in_place) {
      EXPECT_FALSE(r.known) << "the answer's pose is outside every place";
    }
    EXPECT_GE(h.posterior, 0.0);
    EXPECT_LE(h.posterior, 1.0);
    sum += h.posterior;
    ASSERT_GE(h.model, 0);
    ASSERT_LT(h.model, int(map.models.size()));
    const LocalModel& m = map.models[size_t(h.model)];
    double llr = 0;
    std::set<int> q_used, m_used;
    for (const FeatureMatch& fm : h.surfaces) {
      EXPECT_TRUE(q_used.insert(fm.query).second) << "query surface " << fm.query << " matched twice, rank " << k;
      EXPECT_TRUE(m_used.insert(fm.model).second) << "model surface " << fm.model << " matched twice, rank " << k;
      EXPECT_GE(fm.query, 0);
      EXPECT_LT(fm.query, int(query.surfaces.size()));
      EXPECT_GE(fm.model, 0);
      EXPECT_LT(fm.model, int(m.surfaces.size()));
      llr += fm.llr();
    }
    q_used.clear(), m_used.clear();
    for (const FeatureMatch& fm : h.lines) {
      EXPECT_TRUE(q_used.insert(fm.query).second) << "query line " << fm.query << " matched twice, rank " << k;
      EXPECT_TRUE(m_used.insert(fm.model).second) << "model line " << fm.model << " matched twice, rank " << k;
      EXPECT_LT(fm.query, int(query.lines.size()));
      EXPECT_LT(fm.model, int(m.lines.size()));
      llr += fm.llr();
    }
    // The free-space penalty: each contradicted model surface costs the same.
    EXPECT_NEAR(h.free_space_llr, -o.free_space_nats * double(h.contradicted.size()), 1e-9) << "rank " << k;
    for (int c : h.contradicted) EXPECT_TRUE(c >= 0 && c < int(m.surfaces.size())) << "rank " << k;
    llr += h.free_space_llr;
    EXPECT_NEAR(h.score, llr, 1e-3) << "score = sum of the matches' LLRs plus the free-space term, rank " << k;
  }
  EXPECT_LE(sum, 1.0 + 1e-9);
  if (!r.ranked.empty()) {
    EXPECT_EQ(r.score, r.ranked.front().score);
    EXPECT_EQ(r.posterior, r.ranked.front().posterior);
  } else {
    EXPECT_FALSE(r.known);
  }
  if (r.known) {
    EXPECT_GE(r.model, 0);
    EXPECT_GE(r.score, o.min_score);
    EXPECT_TRUE(r.T_map_query.isApprox(map.models[size_t(r.model)].T_map_model * r.T_model_query, 1e-9));
    EXPECT_TRUE(insidePlaceOf(map, size_t(r.model), r.T_map_query, o)) << "the answer's local model holds its pose";
  }
}

}  // namespace facet::rtest
