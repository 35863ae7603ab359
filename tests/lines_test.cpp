// 3-D line segments: a hand-built scene with known answers (a room corner
// with a floor and a board in front), a hidden crease, colour edges, and
// degenerate inputs. The synthetic ground truth is in lines_synth_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/features/lines.h"
#include "core/features/planes.h"
#include "core/point_cloud.h"
#include "core/synth/dataset.h"
#include "core/synth/sensor.h"
#include "synth_world.h"
#include "test_stats.h"

using namespace facet;
using namespace facet::features;
using namespace facet::test;

namespace {


// The hand-built scene, camera frame (y down): a concave room corner whose
// vertical crease passes through (0.3, *, 3.0), walls receding towards it
// from both sides, a floor 1 m below the camera, and a fronto-parallel board
// at z = 1.5 m spanning x in [-0.45, -0.1], y in [-0.3, 0.25].
struct Plane {
  Eigen::Vector3d n;  // towards the camera
  double rho;         // n . p = rho
};
Plane planeThrough(const Eigen::Vector3d& p, Eigen::Vector3d n) {
  n.normalize();
  if (n.dot(p) > 0) n = -n;
  return {n, n.dot(p)};
}
struct CornerScene {
  Eigen::Vector3d corner{0.3, 0.0, 3.0};
  Plane left = planeThrough(corner, Eigen::Vector3d(0.6, 0, -1));    // recedes along (-1, 0, -0.6)
  Plane right = planeThrough(corner, Eigen::Vector3d(-0.6, 0, -1));  // recedes along (1, 0, -0.6)
  Plane floor{Eigen::Vector3d(0, -1, 0), -1.0};                      // y = 1
  double board_z = 1.5, board_x0 = -0.45, board_x1 = -0.1, board_y0 = -0.3, board_y1 = 0.25;
  bool block = false;  // a bar at z = 2 m across the middle of the wall-wall crease
  double block_z = 2.0, block_x0 = 0.1, block_x1 = 0.5, block_y0 = -0.05, block_y1 = 0.05;
  // Depth along z of pixel (u, v), and which surface (0 left, 1 right, 2 floor, 3 board).
  double depth(const PinholeIntrinsics& K, double u, double v, int* surface) const {
    const Eigen::Vector3d r((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1);
    const double xb = r.x() * board_z, yb = r.y() * board_z;
    if (xb >= board_x0 && xb <= board_x1 && yb >= board_y0 && yb <= board_y1) {
      *surface = 3;
      return board_z;
    }
    const double xk = r.x() * block_z, yk = r.y() * block_z;
    if (block && xk >= block_x0 && xk <= block_x1 && yk >= block_y0 && yk <= block_y1) {
      *surface = 4;
      return block_z;
    }
    // A room seen from inside: the nearest positive hit of the three planes.
    double best = 1e9;
    const Plane* ps[3] = {&left, &right, &floor};
    for (int k = 0; k < 3; ++k) {
      const double nr = ps[k]->n.dot(r);
      if (nr >= -1e-9) continue;
      const double t = ps[k]->rho / nr;
      if (t > 0 && t < best) best = t, *surface = k;
    }
    return best;
  }
};

// Renders the corner scene at units 5000 / m; disparity noise sigma_d (px)
// from a fixed seed when > 0 (the Kinect model of DepthNoiseOptions).
cv::Mat renderCorner(const CornerScene& s, const PinholeIntrinsics& K, double sigma_d, cv::Mat* surfaces) {
  cv::Mat depth(K.height, K.width, CV_16UC1);
  if (surfaces) surfaces->create(K.height, K.width, CV_32SC1);
  cv::RNG rng(12345);
  const double fb = K.fx * 0.075;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      int surf = -1;
      double z = s.depth(K, u, v, &surf);
      if (sigma_d > 0) z = fb / (fb / z + rng.gaussian(sigma_d));
      depth.at<uint16_t>(v, u) = z > 0 && z < 10 ? uint16_t(std::lround(z * 5000)) : 0;
      if (surfaces) surfaces->at<int32_t>(v, u) = surf;
    }
  return depth;
}


// The corner scene rendered, back-projected and segmented.
struct CornerFrame {
  cv::Mat surfaces;
  OrganizedCloud cloud;
  PlaneSegmentation planes;
  CornerFrame(const CornerScene& scene, const PinholeIntrinsics& K, double sigma_d) {
    BackProjector(calibrationFor(K, 5000)).run(renderCorner(scene, K, sigma_d, &surfaces), &cloud);
    PlaneSegmenter(K).run(cloud, &planes);
  }
};

// The segment covering most of the pixels of `surface` in `surfaces`.
int segmentOf(const PlaneSegmentation& seg, const cv::Mat& surfaces, int surface) {
  std::map<int, int> votes;
  for (int v = 0; v < surfaces.rows; ++v)
    for (int u = 0; u < surfaces.cols; ++u)
      if (surfaces.at<int32_t>(v, u) == surface && seg.labels.at<int32_t>(v, u) >= 0)
        ++votes[seg.labels.at<int32_t>(v, u)];
  int best = -1;
  for (auto [l, c] : votes)
    if (best < 0 || c > votes[best]) best = l;
  return best;
}

}  // namespace

TEST(LineExtractor, OptionsAreCheckedAndTypesNamed) {
  EXPECT_NO_THROW(LineExtractorOptions{}.Check());
  auto bad = [](auto set) {
    LineExtractorOptions o;
    set(o);
    return o;
  };
  EXPECT_THROW(bad([](auto& o) { o.step_sigmas = 0; }).Check(), std::invalid_argument);
  EXPECT_THROW(bad([](auto& o) { o.max_lines = 0; }).Check(), std::invalid_argument);
  EXPECT_THROW(bad([](auto& o) { o.min_intersection_angle_deg = 95; }).Check(), std::invalid_argument);
  EXPECT_THROW(bad([](auto& o) { o.split_tolerance_px = NAN; }).Check(), std::invalid_argument);
  EXPECT_THROW(bad([](auto& o) { o.canny_high = 10, o.canny_low = 20; }).Check(), std::invalid_argument);
  EXPECT_THROW(LineExtractor(PinholeIntrinsics{}, bad([](auto& o) { o.extent_percentile = 0.6; })),
               std::invalid_argument);
  EXPECT_STREQ(toString(LineType::kOccluding), "occluding");
  EXPECT_STREQ(toString(LineType::kIntersection), "intersection");
  EXPECT_STREQ(toString(LineType::kColour), "colour");
  // The tangent basis is orthonormal and orthogonal to the direction.
  LineSegment3D l;
  l.p0_camera_m = Eigen::Vector3d(0.1, 0.2, 2), l.p1_camera_m = Eigen::Vector3d(0.5, -0.1, 2.5);
  l.direction_camera = (l.p1_camera_m - l.p0_camera_m).normalized();
  const Eigen::Matrix<double, 3, 2> B = directionTangentBasis(l);
  EXPECT_NEAR((B.transpose() * B - Eigen::Matrix2d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR((B.transpose() * l.direction_camera).norm(), 0, 1e-12);
  l.p0_camera_m = Eigen::Vector3d(0, 0, 1), l.p1_camera_m = Eigen::Vector3d(0, 0, 2);  // through the centre
  l.direction_camera = Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(directionTangentBasis(l).allFinite());
}

// Known answers: the wall-wall crease, the wall-floor creases, and the
// board's four occluding edges (snapped onto the board's plane).
void checkCorner(double sigma_d, double dir_tol_deg, double pos_tol_m) {
  SCOPED_TRACE(sigma_d > 0 ? "with disparity noise" : "noise-free");
  const PinholeIntrinsics K;
  const CornerScene scene;
  const CornerFrame fr(scene, K, sigma_d);
  const OrganizedCloud& cloud = fr.cloud;
  const PlaneSegmentation& planes = fr.planes;
  const cv::Mat& surfaces = fr.surfaces;
  const int s_left = segmentOf(planes, surfaces, 0), s_right = segmentOf(planes, surfaces, 1);
  const int s_floor = segmentOf(planes, surfaces, 2), s_board = segmentOf(planes, surfaces, 3);
  ASSERT_TRUE(s_left >= 0 && s_right >= 0 && s_floor >= 0 && s_board >= 0);
  LineExtractor lx(K);
  LineSet out;
  lx.run(cloud, planes, cv::Mat(), &out);
  ASSERT_FALSE(out.lines.empty());
  for (size_t i = 1; i < out.lines.size(); ++i) EXPECT_GE(out.lines[i - 1].length_m, out.lines[i].length_m);
  // The crease: vertical through the corner.
  auto find = [&](int a, int b) -> const LineSegment3D* {
    for (const LineSegment3D& l : out.lines)
      if (l.type == LineType::kIntersection && l.segment_a == std::min(a, b) && l.segment_b == std::max(a, b))
        return &l;
    return nullptr;
  };
  const LineSegment3D* crease = find(s_left, s_right);
  ASSERT_NE(crease, nullptr);
  EXPECT_LT(angleDeg(crease->direction_camera, Eigen::Vector3d::UnitY()), dir_tol_deg);
  for (const Eigen::Vector3d& p : {crease->p0_camera_m, crease->p1_camera_m}) {
    EXPECT_NEAR(p.x(), scene.corner.x(), pos_tol_m);
    EXPECT_NEAR(p.z(), scene.corner.z(), pos_tol_m);
  }
  // Its visible extent: from the top of the image down to the floor (y = 1),
  // less the 1 % trimmed at each end and what the segments leave unlabelled
  // at the image border and at the three-plane corner (measured 4-7 cm, at
  // 3 m 525 px / m * 1/3: 7-12 px).
  const double y_top = (0 - K.cy) / K.fy * scene.corner.z();
  EXPECT_NEAR(std::min(crease->p0_camera_m.y(), crease->p1_camera_m.y()), y_top, 0.09);
  EXPECT_NEAR(std::max(crease->p0_camera_m.y(), crease->p1_camera_m.y()), 1.0, 0.09);
  EXPECT_TRUE(crease->cov_p0_m2.allFinite());
  EXPECT_GT(crease->cov_direction_rad2.determinant(), 0);
  EXPECT_GT(crease->support_px, 100);
  // Wall-floor creases: horizontal, on y = 1, on their wall.
  for (const auto& [wall, plane] : {std::pair{s_left, scene.left}, std::pair{s_right, scene.right}}) {
    const LineSegment3D* l = find(wall, s_floor);
    ASSERT_NE(l, nullptr);
    EXPECT_LT(angleDeg(l->direction_camera, plane.n.cross(scene.floor.n)), dir_tol_deg);
    for (const Eigen::Vector3d& p : {l->p0_camera_m, l->p1_camera_m}) {
      EXPECT_NEAR(p.y(), 1.0, pos_tol_m);
      EXPECT_NEAR(plane.n.dot(p), plane.rho, pos_tol_m);
    }
  }
  // The board's edges: occluding, on the board plane, at its four sides.
  int board_edges = 0;
  for (const LineSegment3D& l : out.lines) {
    if (l.type != LineType::kOccluding) continue;
    EXPECT_EQ(l.segment_a, s_board);
    const Eigen::Vector3d m = 0.5 * (l.p0_camera_m + l.p1_camera_m);
    EXPECT_NEAR(l.p0_camera_m.z(), scene.board_z, pos_tol_m);
    EXPECT_NEAR(l.p1_camera_m.z(), scene.board_z, pos_tol_m);
    // Edge pixels lie up to a pixel inside the board: 1.5 m / 525 = 2.9 mm.
    const double px_m = scene.board_z / K.fx;
    const bool vertical = angleDeg(l.direction_camera, Eigen::Vector3d::UnitY()) < dir_tol_deg;
    const bool horizontal = angleDeg(l.direction_camera, Eigen::Vector3d::UnitX()) < dir_tol_deg;
    EXPECT_TRUE(vertical || horizontal);
    if (vertical) {
      EXPECT_LT(std::min(std::abs(m.x() - scene.board_x0), std::abs(m.x() - scene.board_x1)),
                px_m + pos_tol_m);
    } else if (horizontal) {
      EXPECT_LT(std::min(std::abs(m.y() - scene.board_y0), std::abs(m.y() - scene.board_y1)),
                px_m + pos_tol_m);
    }
    EXPECT_GT(l.length_m, 0.2);
    // The endpoint covariance is positive definite and bigger along the line.
    EXPECT_GT(l.cov_p0_m2.determinant(), 0);
    const Eigen::Vector3d d = l.direction_camera;
    EXPECT_GT(d.dot(l.cov_p0_m2 * d), Eigen::Vector3d::UnitZ().dot(l.cov_p0_m2 * Eigen::Vector3d::UnitZ()));
    // Sideways, in the board's plane: where the outline lies within the edge
    // pixels is shared by all of them, so however many pixels an edge has,
    // its lateral sigma stays at outline_sigma_px (0.29 px) or more; the
    // fit's own part alone would be 0.3 px / sqrt(N), 0.03 px for these.
    const Eigen::Vector3d side = d.cross(Eigen::Vector3d::UnitZ()).normalized();
    for (const Eigen::Matrix3d& C : {l.cov_p0_m2, l.cov_p1_m2}) {
      EXPECT_GT(std::sqrt(side.dot(C * side)), 0.95 * 0.29 * px_m);
      EXPECT_LT(std::sqrt(side.dot(C * side)), 1.0 * px_m);
    }
    ++board_edges;
  }
  EXPECT_EQ(board_edges, 4);
  EXPECT_GT(out.edge_pixels, 0);
}

TEST(LineExtractor, RoomCornerAndBoardNoiseFree) { checkCorner(0, 0.3, 0.003); }
TEST(LineExtractor, RoomCornerAndBoardWithDisparityNoise) { checkCorner(0.07, 1.0, 0.006); }

// A crease hidden in its middle by a nearer bar: one pair of segments (the
// walls go round the bar), two line segments, each ending where the bar's
// outline crosses the crease.
TEST(LineExtractor, HiddenCreaseMiddleGivesTwoSegments) {
  const PinholeIntrinsics K;
  CornerScene scene;
  scene.block = true;
  const CornerFrame fr(scene, K, 0.07);
  const PlaneSegmentation& planes = fr.planes;
  const cv::Mat& surfaces = fr.surfaces;
  const int s_left = segmentOf(planes, surfaces, 0), s_right = segmentOf(planes, surfaces, 1);
  LineExtractor lx(K);
  LineSet out;
  lx.run(fr.cloud, planes, cv::Mat(), &out);
  std::vector<const LineSegment3D*> pieces;
  for (const LineSegment3D& l : out.lines)
    if (l.type == LineType::kIntersection && l.segment_a == std::min(s_left, s_right) &&
        l.segment_b == std::max(s_left, s_right))
      pieces.push_back(&l);
  ASSERT_EQ(pieces.size(), 2u);
  // The bar spans v in [227, 252] at the crease; each piece stops at its
  // outline within a few pixels, and both lie on the true crease.
  const double v_bar0 = K.fy * scene.block_y0 / scene.block_z + K.cy;
  const double v_bar1 = K.fy * scene.block_y1 / scene.block_z + K.cy;
  std::vector<double> inner;  // the end of each piece nearer the bar
  for (const LineSegment3D* l : pieces) {
    const double v0 = std::min(l->p0_px.y(), l->p1_px.y()), v1 = std::max(l->p0_px.y(), l->p1_px.y());
    EXPECT_TRUE(v1 < v_bar0 + 3 || v0 > v_bar1 - 3) << v0 << " " << v1;
    inner.push_back(v1 < v_bar0 + 3 ? v1 : v0);
    EXPECT_LT(angleDeg(l->direction_camera, Eigen::Vector3d::UnitY()), 1.0);
    for (const Eigen::Vector3d& p : {l->p0_camera_m, l->p1_camera_m})
      EXPECT_LT(std::hypot(p.x() - scene.corner.x(), p.z() - scene.corner.z()), 0.006);
  }
  std::sort(inner.begin(), inner.end());
  EXPECT_NEAR(inner[0], v_bar0, 6);
  EXPECT_NEAR(inner[1], v_bar1, 6);
}

TEST(LineExtractor, DegenerateInputsNeverCrash) {
  const PinholeIntrinsics K;
  const BackProjector bp(calibrationFor(K, 5000));
  OrganizedCloud cloud;
  PlaneSegmenter seg(K);
  PlaneSegmentation planes;
  LineExtractor lx(K);
  LineSet out;
  // All depth invalid.
  bp.run(cv::Mat::zeros(K.height, K.width, CV_16UC1), &cloud);
  seg.run(cloud, &planes);
  lx.run(cloud, planes, cv::Mat(), &out);
  EXPECT_TRUE(out.lines.empty());
  EXPECT_EQ(out.edge_pixels, 0);
  // One flat wall filling the image: no steps, one plane, no lines.
  bp.run(cv::Mat(K.height, K.width, CV_16UC1, cv::Scalar(10000)), &cloud);
  seg.run(cloud, &planes);
  lx.run(cloud, planes, cv::Mat(), &out);
  EXPECT_TRUE(out.lines.empty());
  EXPECT_EQ(out.edge_pixels, 0);
  // ... with NaNs scattered in it (isolated holes are no steps either).
  for (size_t i = 0; i < cloud.xyz_m.size(); i += 3 * 7) cloud.xyz_m[i + 2] = NAN;
  lx.run(cloud, planes, cv::Mat(), &out);
  EXPECT_TRUE(out.lines.empty());
  // NaN in x only, and infinities: treated as invalid.
  for (size_t i = 0; i < cloud.xyz_m.size(); i += 3 * 11) cloud.xyz_m[i] = NAN;
  for (size_t i = 0; i < cloud.xyz_m.size(); i += 3 * 13) cloud.xyz_m[i + 2] = INFINITY;
  lx.run(cloud, planes, cv::Mat(), &out);
  EXPECT_TRUE(out.lines.empty());

  // The corner scene with an empty segmentation: occluding edges only (not
  // snapped), no intersections; with labels of another size: the same.
  const CornerScene scene;
  bp.run(renderCorner(scene, K, 0.07, nullptr), &cloud);
  PlaneSegmentation empty;
  lx.run(cloud, empty, cv::Mat(), &out);
  EXPECT_GE(out.lines.size(), 4u);
  for (const LineSegment3D& l : out.lines) {
    EXPECT_EQ(l.type, LineType::kOccluding);
    EXPECT_EQ(l.segment_a, -1);
    EXPECT_TRUE(l.cov_p0_m2.allFinite() && l.cov_p1_m2.allFinite() && l.cov_direction_rad2.allFinite());
    EXPECT_NEAR(l.p0_camera_m.z(), scene.board_z, 0.03);  // unsnapped: the edge pixels' own depth
  }
  PlaneSegmentation odd;
  odd.labels = cv::Mat(10, 10, CV_32SC1, cv::Scalar(0));
  odd.segments.resize(1);
  lx.run(cloud, odd, cv::Mat(), &out);
  for (const LineSegment3D& l : out.lines) EXPECT_EQ(l.type, LineType::kOccluding);
  // Labels that index past the segments (a corrupted segmentation) are ignored.
  seg.run(cloud, &planes);
  PlaneSegmentation corrupt = planes;
  corrupt.labels = planes.labels.clone();
  corrupt.labels(cv::Rect(0, 0, 300, 200)).setTo(1000);
  lx.run(cloud, corrupt, cv::Mat(), &out);
  for (const LineSegment3D& l : out.lines) {
    EXPECT_LT(l.segment_a, int(corrupt.segments.size()));
    EXPECT_LT(l.segment_b, int(corrupt.segments.size()));
  }
  // A grey image of the wrong size or type is ignored, even with colour edges on.
  LineExtractorOptions colour;
  colour.colour_edges = true;
  LineExtractor lc(K, colour);
  lc.run(cloud, planes, cv::Mat(7, 9, CV_8UC1, cv::Scalar(0)), &out);
  lc.run(cloud, planes, cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(0)), &out);
  EXPECT_EQ(out.colour_edge_pixels, 0);

  // Tiny images and clouds of another size than K's (re-allocated; K scaled).
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(2, 3), cv::Size(3, 2), cv::Size(40, 30)}) {
    const PinholeIntrinsics k = K.scaled(size.width, size.height);
    const BackProjector small_bp(calibrationFor(k, 5000));
    OrganizedCloud small;
    small_bp.run(renderCorner(scene, k, 0, nullptr), &small);
    PlaneSegmenter small_seg(k);
    PlaneSegmentation small_planes;
    small_seg.run(small, &small_planes);
    lx.run(small, small_planes, cv::Mat(), &out);  // the 640 x 480 extractor
    for (const LineSegment3D& l : out.lines) EXPECT_TRUE(l.p0_camera_m.allFinite());
    LineExtractor small_lx(k, colour);
    small_lx.run(small, small_planes, cv::Mat(size, CV_8UC1, cv::Scalar(0)), &out);
    small_lx.run(cloud, planes, cv::Mat(), &out);  // and back to full size
    EXPECT_FALSE(out.lines.empty());
  }
  // Half resolution: the same scene, K scaled, the same board edges.
  const PinholeIntrinsics half = K.scaled(320, 240);
  const BackProjector half_bp(calibrationFor(half, 5000));
  OrganizedCloud half_cloud;
  half_bp.run(renderCorner(scene, half, 0, nullptr), &half_cloud);
  PlaneSegmenter half_seg(half);
  half_seg.run(half_cloud, &planes);
  LineExtractorOptions short_lines;
  short_lines.min_length_px = 10;
  LineExtractor lh(K, short_lines);
  lh.run(half_cloud, planes, cv::Mat(), &out);
  int board = 0;
  for (const LineSegment3D& l : out.lines)
    if (l.type == LineType::kOccluding && std::abs(l.p0_camera_m.z() - scene.board_z) < 0.01) ++board;
  EXPECT_EQ(board, 4);
  // Empty cloud, and a cloud whose buffer is short.
  OrganizedCloud none;
  lx.run(none, planes, cv::Mat(), &out);
  EXPECT_TRUE(out.lines.empty());
  none.width = 640, none.height = 480;
  lx.run(none, planes, cv::Mat(), &out);
  EXPECT_TRUE(out.lines.empty());
}

TEST(LineExtractor, ColourEdgesLieOnTheirPlane) {
  const PinholeIntrinsics K;
  const CornerScene scene;
  const CornerFrame fr(scene, K, 0.07);
  const OrganizedCloud& cloud = fr.cloud;
  const PlaneSegmentation& planes = fr.planes;
  const cv::Mat& surfaces = fr.surfaces;
  // A dark vertical stripe on the right wall, 0.4-0.5 m from the crease.
  const Eigen::Vector3d along = Eigen::Vector3d(1, 0, -0.6).normalized();
  cv::Mat gray(K.height, K.width, CV_8UC1, cv::Scalar(180));
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      if (surfaces.at<int32_t>(v, u) != 1) continue;
      int s;
      const double z = scene.depth(K, u, v, &s);
      const Eigen::Vector3d p((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
      const double t = (p - scene.corner).dot(along);
      if (t > 0.4 && t < 0.5) gray.at<uint8_t>(v, u) = 40;
    }
  LineExtractorOptions o;
  o.colour_edges = true;
  LineExtractor lx(K, o);
  LineSet out;
  lx.run(cloud, planes, gray, &out);
  EXPECT_GT(out.colour_edge_pixels, 100);
  const int s_right = segmentOf(planes, surfaces, 1);
  int colour = 0;
  for (const LineSegment3D& l : out.lines) {
    if (l.type != LineType::kColour) continue;
    ++colour;
    EXPECT_EQ(l.segment_a, s_right);
    EXPECT_LT(angleDeg(l.direction_camera, Eigen::Vector3d::UnitY()), 1.0);
    for (const Eigen::Vector3d& p : {l.p0_camera_m, l.p1_camera_m}) {
      EXPECT_NEAR(scene.right.n.dot(p), scene.right.rho, 0.005);
      const double t = (p - scene.corner).dot(along);
      EXPECT_TRUE(std::abs(t - 0.4) < 0.01 || std::abs(t - 0.5) < 0.01) << t;
    }
  }
  EXPECT_EQ(colour, 2);  // both sides of the stripe
  // Off by default.
  LineExtractor plain(K);
  plain.run(cloud, planes, gray, &out);
  for (const LineSegment3D& l : out.lines) EXPECT_NE(l.type, LineType::kColour);
}
