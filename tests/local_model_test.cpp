// Local models (core/recognition): moving surfaces and lines between frames
// (the covariance transform is the Jacobian of re-measuring the plane),
// ranking by informativeness, and fusing one viewpoint's images into one
// local model.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/recognition/local_model.h"
#include "core/recognition/model_builder.h"
#include "recognition_support.h"

namespace facet {
namespace {

using namespace recognition;
using namespace rtest;
using Poses = std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>;

// ------------------------------------------------------------ transforms

// (s1, s2, rho) of the plane of `s` perturbed by (s1, s2, drho), moved by T_b_a
// and measured again about `b` (the moved surface): the map whose Jacobian
// the covariance transform must be.
Eigen::Vector3d remeasure(const ModelSurface& s, const ModelSurface& b, const Eigen::Isometry3d& T_b_a,
                          const Eigen::Vector3d& x) {
  const Eigen::Vector3d n_a = (s.R_model_surface * Eigen::Vector3d(x[0], x[1], 1.0)).normalized();
  const double rho_a = s.rho_m + x[2];
  const Eigen::Vector3d n_b = T_b_a.linear() * n_a;
  // A point of the perturbed plane moved to b fixes the moved plane's offset.
  const Eigen::Vector3d p_a = n_a * rho_a;
  const double rho_b = n_b.dot(T_b_a * p_a);
  const Eigen::Vector3d v = b.R_model_surface.transpose() * n_b;
  return Eigen::Vector3d(v.x() / v.z(), v.y() / v.z(), rho_b - b.rho_m);
}

TEST(TransformSurface, RoundTripPlaneAndCovarianceJacobian) {
  Eigen::Matrix3d A;
  A << 0.010, 0.002, 0.000, -0.003, 0.008, 0.000, 0.004, -0.002, 0.012;
  const Eigen::Matrix3d cov = A * A.transpose();  // correlated (s1, s2, rho)
  const ModelSurface s = makeSurface(Eigen::Vector3d(0.2, -0.1, -1), Eigen::Vector3d(0.3, 0.2, 2.5),
                                     Eigen::Vector3d(1, 0.1, 0), Eigen::Vector4d(-0.5, 0.7, -0.4, 0.3), 1234, cov);
  const Eigen::Isometry3d T = pose(0.7, Eigen::Vector3d(0.3, 1, 0.2), Eigen::Vector3d(0.4, -0.2, 1.1));

  const ModelSurface b = transformSurface(s, T);
  // The moved plane: unit normal, n . p = rho at its centroid and at any
  // moved point of the original plane; the axes stay a rotation with z = n.
  EXPECT_NEAR(b.n.norm(), 1.0, 1e-12);
  EXPECT_NEAR(b.n.dot(b.centroid_m), b.rho_m, 1e-12);
  EXPECT_TRUE(b.centroid_m.isApprox(T * s.centroid_m, 1e-12));
  for (const Eigen::Vector2d& uv : {Eigen::Vector2d(0.4, -0.3), Eigen::Vector2d(-1.5, 2.0)}) {
    const Eigen::Vector3d p = s.centroid_m + s.R_model_surface.col(0) * uv.x() + s.R_model_surface.col(1) * uv.y();
    EXPECT_NEAR(b.n.dot(T * p), b.rho_m, 1e-12);
  }
  EXPECT_TRUE((b.R_model_surface.transpose() * b.R_model_surface).isIdentity(1e-12));
  EXPECT_NEAR(b.R_model_surface.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(b.R_model_surface.col(2).isApprox(b.n, 1e-12));
  // Rho changed (the origin moved): the test below is not trivially B = I.
  EXPECT_GT(std::abs(b.rho_m - s.rho_m), 0.1);

  // Back by T^-1: the same surface.
  const ModelSurface back = transformSurface(b, T.inverse());
  EXPECT_TRUE(back.n.isApprox(s.n, 1e-12));
  EXPECT_NEAR(back.rho_m, s.rho_m, 1e-12);
  EXPECT_TRUE(back.centroid_m.isApprox(s.centroid_m, 1e-12));
  EXPECT_TRUE(back.R_model_surface.isApprox(s.R_model_surface, 1e-12));
  EXPECT_LT((back.cov_s1_s2_rho - s.cov_s1_s2_rho).norm(), 1e-12 * s.cov_s1_s2_rho.norm() + 1e-18);
  EXPECT_EQ(back.extent_m, s.extent_m);
  EXPECT_EQ(back.pixel_count, s.pixel_count);

  // Covariance: J C J^T with J the numerical Jacobian of "perturb, move,
  // measure again".
  Eigen::Matrix3d J;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d dx = Eigen::Vector3d::Zero();
    dx[k] = h;
    J.col(k) = (remeasure(s, b, T, dx) - remeasure(s, b, T, -dx)) / (2 * h);
  }
  EXPECT_TRUE(remeasure(s, b, T, Eigen::Vector3d::Zero()).isZero(1e-12));
  const Eigen::Matrix3d expected = J * cov * J.transpose();
  EXPECT_LT((b.cov_s1_s2_rho - expected).norm(), 1e-6 * expected.norm())
      << "transformSurface's covariance\n" << b.cov_s1_s2_rho << "\nnumerical\n" << expected;
}

TEST(TransformLine, RoundTripAndCovariance) {
  ModelLine l;
  l.p0_m = Eigen::Vector3d(-0.2, 0.5, 2.0);
  l.p1_m = Eigen::Vector3d(0.6, 0.4, 2.3);
  l.length_m = (l.p1_m - l.p0_m).norm();
  l.direction = (l.p1_m - l.p0_m) / l.length_m;
  Eigen::Matrix3d A;
  A << 0.01, 0.003, 0, 0, 0.02, 0.001, 0.002, 0, 0.03;
  l.cov_p0_m2 = A * A.transpose();
  l.cov_p1_m2 = 2 * A.transpose() * A;
  l.type = 2, l.support_px = 77;
  const Eigen::Isometry3d T = pose(-1.1, Eigen::Vector3d(1, -0.5, 0.3), Eigen::Vector3d(-0.3, 0.8, 0.5));
  const ModelLine b = transformLine(l, T);
  EXPECT_TRUE(b.p0_m.isApprox(T * l.p0_m, 1e-12));
  EXPECT_TRUE(b.p1_m.isApprox(T * l.p1_m, 1e-12));
  EXPECT_TRUE(b.direction.isApprox((b.p1_m - b.p0_m) / b.length_m, 1e-12));
  EXPECT_NEAR(b.length_m, (b.p1_m - b.p0_m).norm(), 1e-12);
  // A covariance moves with the points: the variance along any direction v
  // in a equals that along R v in b.
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -1, 0.5)}) {
    const Eigen::Vector3d w = T.linear() * v;
    EXPECT_NEAR(w.dot(b.cov_p0_m2 * w), v.dot(l.cov_p0_m2 * v), 1e-15);
    EXPECT_NEAR(w.dot(b.cov_p1_m2 * w), v.dot(l.cov_p1_m2 * v), 1e-15);
  }
  const ModelLine back = transformLine(b, T.inverse());
  EXPECT_TRUE(back.p0_m.isApprox(l.p0_m, 1e-12));
  EXPECT_TRUE(back.p1_m.isApprox(l.p1_m, 1e-12));
  EXPECT_TRUE(back.direction.isApprox(l.direction, 1e-12));
  EXPECT_TRUE(back.cov_p0_m2.isApprox(l.cov_p0_m2, 1e-12));
  EXPECT_TRUE(back.cov_p1_m2.isApprox(l.cov_p1_m2, 1e-12));
  EXPECT_EQ(back.type, 2);
  EXPECT_EQ(back.support_px, 77);
}

// ------------------------------------------------------------ ranking

TEST(RankSurfaces, RareFloorFirstAndTiesKeepTheirOrder) {
  // Camera frame: y down, so a floor's normal (towards the camera) is -y.
  std::vector<ModelSurface> s;
  auto add = [&](const Eigen::Vector3d& n, int pixels, double tag) {
    ModelSurface m = makeSurface(n, -2.0 * n, Eigen::Vector3d(0.3, 0.2, 0.1).cross(n), Eigen::Vector4d(-1, 1, -1, 1),
                                 pixels);
    m.area_m2 = tag;  // identifies the surface after sorting
    s.push_back(m);
  };
  add(Eigen::Vector3d(1, 0, 0), 20000, 0);   // walls facing +x ...
  add(Eigen::Vector3d(1, 0, 0), 15000, 1);
  add(Eigen::Vector3d(0, 0, -1), 20000, 2);  // ... and -z
  add(Eigen::Vector3d(0, 0, -1), 10000, 3);
  add(Eigen::Vector3d(1, 0, 0), 10000, 4);
  add(Eigen::Vector3d(0, 0, -1), 15000, 5);
  add(Eigen::Vector3d(0, -1, 0), 800, 6);    // the floor: 800 pixels
  add(Eigen::Vector3d(0, 0, -1), 10000, 7);  // same weight as 3 and 4
  add(Eigen::Vector3d(1, 0, 0), 10000, 8);
  rankSurfaces(&s);
  ASSERT_EQ(s.size(), 9u);
  EXPECT_EQ(s[0].area_m2, 6) << "the floor (fewest pixels, only surface facing up) ranks first";
  EXPECT_NEAR(s[0].informativeness, 1.0, 1e-12);  // 800 / 800
  // Walls: pixels / 55000 (x) and pixels / 55000 (z) -- equal totals, so
  // equal pixel counts tie, and ties keep the input order.
  std::vector<double> order;
  for (const auto& m : s) order.push_back(m.area_m2);
  EXPECT_EQ(order, (std::vector<double>{6, 0, 2, 1, 5, 3, 4, 7, 8}));
  EXPECT_NEAR(s[1].informativeness, 20000.0 / 55000, 1e-12);
  for (size_t i = 1; i < s.size(); ++i) EXPECT_GE(s[i - 1].informativeness, s[i].informativeness);
}

// ------------------------------------------------------------ fusion

// One wall at z = 3 m seen from one position: view a straight on (world x
// -1.5..1.5, y -1.2..0.9), view b turned 30 deg about the vertical (camera
// y) seeing x 0.2..3.2, y -1.0..1.1; b also sees a parallel wall 0.4 m
// behind, a sees the floor.
struct TwoViews {
  std::vector<LocalModel> parts;
  Poses T_a_part;
  Eigen::Isometry3d X = pose(0.1, Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0.01, 0, 0));  // b's second source

  explicit TwoViews(int pixels_a, int pixels_b) {
    const Eigen::Isometry3d T_ab = pose(30 * kDeg, Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero());
    const Eigen::Matrix3d R_ba = T_ab.linear().transpose();
    const Eigen::Vector3d n(0, 0, -1);
    LocalModel a;
    a.name = "frame-a";
    a.source_frames = {"frame-a"};
    a.T_model_source = {Eigen::Isometry3d::Identity()};
    // a's x axis = world x, y = n x x = world -y: y extent is -(world y).
    a.surfaces.push_back(makeSurface(n, Eigen::Vector3d(0, 0, 3), Eigen::Vector3d::UnitX(),
                                     Eigen::Vector4d(-1.5, 1.5, -0.9, 1.2), pixels_a));
    a.surfaces.push_back(makeSurface(Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1.2, 2.0),
                                     Eigen::Vector3d::UnitX(), Eigen::Vector4d(-1, 1, -0.5, 0.5), 2000));
    ModelLine edge;  // the wall's top edge, seen by both
    edge.p0_m = Eigen::Vector3d(-1.0, -1.2, 3), edge.p1_m = Eigen::Vector3d(1.5, -1.2, 3);
    edge.length_m = 2.5, edge.direction = Eigen::Vector3d::UnitX();
    edge.cov_p0_m2 = edge.cov_p1_m2 = 1e-4 * Eigen::Matrix3d::Identity();
    a.lines.push_back(edge);
    LocalModel b;
    b.name = "frame-b";
    b.source_frames = {"frame-b", "frame-b2"};
    b.T_model_source = {Eigen::Isometry3d::Identity(), X};
    // b's x axis = world -x, so its y = world +y.
    b.surfaces.push_back(makeSurface(R_ba * n, R_ba * Eigen::Vector3d(1.7, 0.05, 3), R_ba * -Eigen::Vector3d::UnitX(),
                                     Eigen::Vector4d(-1.5, 1.5, -1.05, 1.05), pixels_b));
    b.surfaces.push_back(makeSurface(R_ba * n, R_ba * Eigen::Vector3d(2.5, 0, 3.4), R_ba * Eigen::Vector3d::UnitX(),
                                     Eigen::Vector4d(-0.5, 0.5, -1, 1), 1500));
    ModelLine edge_b = edge;  // the same edge, a bit further along
    edge_b.p0_m = R_ba * Eigen::Vector3d(0.5, -1.2, 3.005), edge_b.p1_m = R_ba * Eigen::Vector3d(1.4, -1.2, 3.005);
    edge_b.length_m = 0.9, edge_b.direction = R_ba * Eigen::Vector3d::UnitX();
    ModelLine other = edge_b;  // a vertical line elsewhere
    other.p0_m = R_ba * Eigen::Vector3d(2.5, -1, 3.4), other.p1_m = R_ba * Eigen::Vector3d(2.5, 1, 3.4);
    other.length_m = 2, other.direction = R_ba * Eigen::Vector3d::UnitY();
    b.lines = {edge_b, other};
    parts = {a, b};
    T_a_part = {Eigen::Isometry3d::Identity(), T_ab};
  }
};

// World-x and world-y span of a fused surface's extent box (frame a).
Eigen::Vector4d worldSpan(const ModelSurface& s) {
  Eigen::Vector4d span(1e9, -1e9, 1e9, -1e9);
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d p = s.centroid_m + s.R_model_surface.col(0) * s.extent_m[c & 1 ? 1 : 0] +
                              s.R_model_surface.col(1) * s.extent_m[c & 2 ? 3 : 2];
    span[0] = std::min(span[0], p.x()), span[1] = std::max(span[1], p.x());
    span[2] = std::min(span[2], p.y()), span[3] = std::max(span[3], p.y());
  }
  return span;
}

TEST(FuseLocalModels, OneWallFromTwoViewingAnglesBecomesOneSurface) {
  // Both branches: the first view better supported, then the second.
  for (const auto& px : {std::pair<int, int>{6000, 3000}, std::pair<int, int>{3000, 6000}}) {
    SCOPED_TRACE("pixels a " + std::to_string(px.first) + ", b " + std::to_string(px.second));
    const TwoViews v(px.first, px.second);
    const LocalModel f = fuseLocalModels(v.parts, v.T_a_part, 40, 30);
    EXPECT_EQ(f.name, "frame-a");
    ASSERT_EQ(f.surfaces.size(), 3u) << "the wall once, the floor and the wall behind apart";
    int walls = 0;
    for (const auto& s : f.surfaces) {
      ASSERT_NEAR(s.n.norm(), 1.0, 1e-9);
      EXPECT_NEAR(s.n.dot(s.centroid_m), s.rho_m, 1e-9);
      if (s.n.z() > 0.99 || s.n.z() < -0.99) {
        if (std::abs(s.rho_m + 3.0) < 1e-6) {
          ++walls;
          EXPECT_EQ(s.pixel_count, 9000);
          const Eigen::Vector4d span = worldSpan(s);
          EXPECT_NEAR(span[0], -1.5, 1e-6) << "covers view a's left end";
          EXPECT_NEAR(span[1], 3.2, 1e-6) << "and view b's right end";
          EXPECT_NEAR(span[2], -1.2, 1e-6);
          EXPECT_NEAR(span[3], 1.1, 1e-6);
        } else {
          EXPECT_NEAR(s.rho_m, -3.4, 1e-6) << "the parallel wall behind stays separate";
          EXPECT_EQ(s.pixel_count, 1500);
        }
      } else {
        EXPECT_NEAR(s.n.y(), -1.0, 1e-9);  // the floor
        EXPECT_EQ(s.pixel_count, 2000);
      }
    }
    EXPECT_EQ(walls, 1);
    // Ranked again.
    for (size_t i = 1; i < f.surfaces.size(); ++i)
      EXPECT_GE(f.surfaces[i - 1].informativeness, f.surfaces[i].informativeness);
    // The shared edge once, the vertical line kept.
    EXPECT_EQ(f.lines.size(), 2u);
    // Sources carried over, poses composed into frame a.
    ASSERT_EQ(f.source_frames, (std::vector<std::string>{"frame-a", "frame-b", "frame-b2"}));
    ASSERT_EQ(f.T_model_source.size(), 3u);
    EXPECT_TRUE(f.T_model_source[0].isApprox(Eigen::Isometry3d::Identity()));
    EXPECT_TRUE(f.T_model_source[1].isApprox(v.T_a_part[1], 1e-12));
    EXPECT_TRUE(f.T_model_source[2].isApprox(v.T_a_part[1] * v.X, 1e-12));
  }
}

}  // namespace
}  // namespace facet
