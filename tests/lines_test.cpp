// 3-D line segments: a hand-built scene with known answers (a room corner
// with a floor and a board in front), degenerate inputs, and the synthetic
// generator's exact ground truth (full Kinect noise, 640 x 480).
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

using namespace facet;
using namespace facet::features;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / double(v.size());
}
// Share of NEES values above the chi-square 99 % bound of their DoF.
double beyond99(const std::vector<double>& nees, int dof) {
  const double bound = dof == 1 ? 6.635 : dof == 2 ? 9.210 : 11.345;
  return nees.empty() ? 0
                      : double(std::count_if(nees.begin(), nees.end(), [&](double x) { return x > bound; })) /
                            double(nees.size());
}
double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {  // between undirected lines
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) * kRadToDeg;
}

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

RgbdCalibration calibrationFor(const PinholeIntrinsics& K, double units) {
  RgbdCalibration c;
  c.depth = c.color = K;
  c.depth_units_per_m = units;
  return c;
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

// The ground-truth surfaces seen in the 5 x 5 window around pixel x: an
// occluding edge lies on one of them (at a box's silhouette edge on the side
// face, 1-2 px wide, rather than the front face), so its error is the
// distance to the nearest of their planes. Near side or not is checked
// separately (SyntheticFramesAgainstGroundTruth, near_side).
std::vector<int> surfacesAround(const synth::SensorFrame& f, const Eigen::Vector2f& x) {
  std::vector<int> out;
  const int u0 = int(std::lround(x.x())), v0 = int(std::lround(x.y()));
  for (int v = v0 - 2; v <= v0 + 2; ++v)
    for (int u = u0 - 2; u <= u0 + 2; ++u) {
      if (u < 0 || v < 0 || u >= f.labels.cols || v >= f.labels.rows) continue;
      const int g = f.labels.at<int32_t>(v, u);
      if (g >= 0 && f.depth_true_m.at<float>(v, u) > 0 && std::find(out.begin(), out.end(), g) == out.end())
        out.push_back(g);
    }
  return out;
}
// The nearest true depth in the 3 x 3 window (0 when there is none).
float nearestDepthAround(const synth::SensorFrame& f, const Eigen::Vector2f& x) {
  float best = 0;
  const int u0 = int(std::lround(x.x())), v0 = int(std::lround(x.y()));
  for (int v = v0 - 1; v <= v0 + 1; ++v)
    for (int u = u0 - 1; u <= u0 + 1; ++u) {
      if (u < 0 || v < 0 || u >= f.labels.cols || v >= f.labels.rows) continue;
      const float z = f.depth_true_m.at<float>(v, u);
      if (z > 0 && (best == 0 || z < best)) best = z;
    }
  return best;
}

Eigen::Matrix<double, 3, 2> basisOrthogonalTo(const Eigen::Vector3d& d) {
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = d.unitOrthogonal();
  B.col(1) = d.cross(B.col(0)).normalized();
  return B;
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

TEST(LineExtractor, SyntheticFramesAgainstGroundTruth) {
  const test::SynthWorld& w = test::synthWorld();
  synth::SensorModel s;  // 640 x 480, full noise
  const BackProjector bp(calibrationFor(s.K, s.depth_units_per_m));
  PlaneSegmenter seg(s.K);
  LineExtractorOptions with_colour;
  with_colour.colour_edges = true;
  LineExtractor lx(s.K), lxc(s.K, with_colour);
  OrganizedCloud cloud;
  PlaneSegmentation planes;
  LineSet out, out_c;
  cv::Mat gray;

  std::map<LineType, int> count;
  int frames = 0, snapped = 0, unmapped = 0, parallel = 0, occ_checked = 0, occ_near = 0;
  std::vector<double> int_dir_deg, int_pos_mm, int_dir_nees, int_end_nees;
  std::vector<double> occ_mm, occ_snapped_mm, occ_free_mm, occ_tilt_deg, occ_nees_snapped, occ_nees_free,
      col_mm;
  // Every place of the building, looking along its own yaw and 0.6 rad to
  // either side: 39 views of offices, kitchens, living rooms, corridors.
  const int places = int(w.plan.places.size());
  for (int view = 0; view < 3 * (places - 1); ++view) {
    const synth::Place& pl = w.plan.places[size_t(1 + view / 3)];
    const float yaw = pl.yaw_rad + 0.6f * float(view % 3 == 1) - 0.6f * float(view % 3 == 2);
    const synth::SensorFrame f = synth::renderSensorFrame(
        w.scene, w.bvh, synth::cameraPose(pl.position_m, yaw, pl.pitch_rad), s, uint64_t(100 + view), 2);
    bp.run(f.depth_raw, &cloud);
    seg.run(cloud, &planes);
    cv::cvtColor(f.color_bgr, gray, cv::COLOR_BGR2GRAY);
    lx.run(cloud, planes, gray, &out);
    lxc.run(cloud, planes, gray, &out_c);
    ++frames;
    std::map<int, synth::VisiblePlane> gt;
    for (const synth::VisiblePlane& p : f.planes) gt[p.surface] = p;
    // Coplanar GT surfaces (a wall split round a door) are one plane: each
    // surface maps to the first of its plane's surfaces.
    std::map<int, int> group;
    for (const synth::VisiblePlane& p : f.planes) {
      group[p.surface] = p.surface;
      for (const synth::VisiblePlane& q : f.planes) {
        if (q.surface >= p.surface) break;
        if (p.normal_camera.dot(q.normal_camera) > std::cos(0.5 * M_PI / 180) &&
            std::abs(p.offset_m - q.offset_m) < 0.005) {
          group[p.surface] = group[q.surface];
          break;
        }
      }
    }
    // Segment -> GT plane by majority of its pixels (at least half).
    const int S = int(planes.segments.size());
    std::vector<std::map<int, int>> votes(static_cast<size_t>(S));
    for (int v = 0; v < s.K.height; ++v)
      for (int u = 0; u < s.K.width; ++u) {
        const int l = planes.labels.at<int32_t>(v, u), g = f.labels.at<int32_t>(v, u);
        if (l >= 0 && g >= 0 && group.count(g)) ++votes[size_t(l)][group[g]];
      }
    std::vector<int> seg_gt(size_t(S), -1);
    for (int l = 0; l < S; ++l)
      for (auto [g, c] : votes[size_t(l)])
        if (c >= 0.5 * planes.segments[size_t(l)].pixel_count) seg_gt[size_t(l)] = g;

    for (const LineSegment3D& l : out.lines) {
      ++count[l.type];
      ASSERT_TRUE(l.p0_camera_m.allFinite() && l.p1_camera_m.allFinite());
      ASSERT_NEAR(l.direction_camera.norm(), 1.0, 1e-9);
      ASSERT_NEAR((l.p1_camera_m - l.p0_camera_m).norm(), l.length_m, 1e-9);
      ASSERT_TRUE(l.cov_p0_m2.determinant() > 0 && l.cov_p1_m2.determinant() > 0 &&
                  l.cov_direction_rad2.determinant() > 0);
      if (l.type == LineType::kIntersection) {
        const int ga = seg_gt[size_t(l.segment_a)], gb = seg_gt[size_t(l.segment_b)];
        if (ga < 0 || gb < 0) {  // a segment spanning several GT planes
          ++unmapped;
          continue;
        }
        const Eigen::Vector3d na = gt[ga].normal_camera.cast<double>(),
                              nb = gt[gb].normal_camera.cast<double>();
        Eigen::Vector3d d_gt = na.cross(nb);
        if (d_gt.norm() < std::sin(5 * M_PI / 180)) {  // parallel GT planes: a false crease
          ++parallel;
          continue;
        }
        d_gt.normalize();
        if (d_gt.dot(l.direction_camera) < 0) d_gt = -d_gt;
        int_dir_deg.push_back(angleDeg(l.direction_camera, d_gt));
        // Direction NEES in the documented tangent basis: d_gt ~ d + B delta.
        const Eigen::Matrix<double, 3, 2> B = directionTangentBasis(l);
        const Eigen::Vector2d delta = B.transpose() * d_gt / l.direction_camera.dot(d_gt);
        int_dir_nees.push_back(delta.dot(l.cov_direction_rad2.inverse() * delta));
        // Endpoints across the GT line (their position along it is not known).
        Eigen::Matrix3d M;
        M.row(0) = na.transpose(), M.row(1) = nb.transpose(), M.row(2) = d_gt.transpose();
        const Eigen::Vector3d o = M.inverse() * Eigen::Vector3d(gt[ga].offset_m, gt[gb].offset_m, 0);
        const Eigen::Matrix<double, 3, 2> P = basisOrthogonalTo(d_gt);
        for (const auto& [p, C] :
             {std::pair{l.p0_camera_m, l.cov_p0_m2}, std::pair{l.p1_camera_m, l.cov_p1_m2}}) {
          const Eigen::Vector2d e = P.transpose() * (p - o);
          int_pos_mm.push_back(1e3 * e.norm());
          int_end_nees.push_back(e.dot((P.transpose() * C * P).inverse() * e));
        }
      } else if (l.type == LineType::kOccluding) {
        snapped += l.segment_a >= 0;
        // Near side: the midpoint at the nearest true depth around it (within
        // 3 sigma_z plus 1 %), not at the far one.
        const Eigen::Vector3d mid = 0.5 * (l.p0_camera_m + l.p1_camera_m);
        const Eigen::Vector2f mid_px = 0.5f * (l.p0_px + l.p1_px);
        const float z_near = nearestDepthAround(f, mid_px);
        if (z_near > 0) {
          ++occ_checked;
          occ_near += std::abs(mid.z() - z_near) < 3 * lx.noise().sigmaZ(z_near) + 0.01 * z_near;
        }
        double tilt = 90;
        for (int g : surfacesAround(f, mid_px))
          tilt = std::min(
              tilt,
              std::asin(std::min(1.0, std::abs(gt[g].normal_camera.cast<double>().dot(l.direction_camera)))) *
                  kRadToDeg);
        if (tilt < 90) occ_tilt_deg.push_back(tilt);
        for (const auto& [p, x, C] : {std::tuple{l.p0_camera_m, l.p0_px, l.cov_p0_m2},
                                      std::tuple{l.p1_camera_m, l.p1_px, l.cov_p1_m2}}) {
          int g = -1;
          double e = 0;
          for (int h : surfacesAround(f, x)) {
            const double eh = gt[h].normal_camera.cast<double>().dot(p) - gt[h].offset_m;
            if (g < 0 || std::abs(eh) < std::abs(e)) g = h, e = eh;
          }
          if (g < 0) continue;
          const Eigen::Vector3d n = gt[g].normal_camera.cast<double>();
          occ_mm.push_back(1e3 * std::abs(e));
          (l.segment_a >= 0 ? occ_snapped_mm : occ_free_mm).push_back(1e3 * std::abs(e));
          (l.segment_a >= 0 ? occ_nees_snapped : occ_nees_free).push_back(e * e / n.dot(C * n));
        }
      }
    }
    for (const LineSegment3D& l : out_c.lines) {
      if (l.type != LineType::kColour) continue;
      ++count[l.type];
      const int g = seg_gt[size_t(l.segment_a)];
      if (g < 0) continue;
      for (const Eigen::Vector3d& p : {l.p0_camera_m, l.p1_camera_m})
        col_mm.push_back(1e3 * std::abs(gt[g].normal_camera.cast<double>().dot(p) - gt[g].offset_m));
    }
  }
  const int n_int = int(int_dir_deg.size()) + unmapped + parallel;
  std::printf(
      "lines per frame over %d frames: occluding %.1f (%.0f %% snapped onto a plane), intersection %.1f, "
      "colour (when on) %.1f\n",
      frames, double(count[LineType::kOccluding]) / frames,
      100.0 * snapped / std::max(count[LineType::kOccluding], 1),
      double(count[LineType::kIntersection]) / frames, double(count[LineType::kColour]) / frames);
  std::printf(
      "intersections: direction error median %.2f deg p90 %.2f deg; endpoint to GT line median %.1f mm "
      "p90 %.1f mm; of %d: %zu on two GT planes, %d on a segment spanning several, %d between parallel "
      "GT planes\n",
      median(int_dir_deg), percentile(int_dir_deg, 0.9), median(int_pos_mm), percentile(int_pos_mm, 0.9),
      n_int, int_dir_deg.size(), unmapped, parallel);
  std::printf(
      "  NEES (2 DoF: mean 2, median 1.39, 1 %% beyond 9.21): direction mean %.1f median %.2f, %.1f %% "
      "beyond; endpoint across the line mean %.1f median %.2f, %.1f %% beyond\n",
      mean(int_dir_nees), median(int_dir_nees), 100 * beyond99(int_dir_nees, 2), mean(int_end_nees),
      median(int_end_nees), 100 * beyond99(int_end_nees, 2));
  std::printf(
      "occluding: endpoint to the true surface median %.1f mm p90 %.1f mm (snapped %.1f / %.1f, "
      "unsnapped %.1f / %.1f); direction out of that plane median %.2f deg p90 %.2f deg; on the near "
      "side %.1f %% of %d\n",
      median(occ_mm), percentile(occ_mm, 0.9), median(occ_snapped_mm), percentile(occ_snapped_mm, 0.9),
      median(occ_free_mm), percentile(occ_free_mm, 0.9), median(occ_tilt_deg), percentile(occ_tilt_deg, 0.9),
      100.0 * occ_near / std::max(occ_checked, 1), occ_checked);
  std::printf(
      "  NEES along the GT normal (1 DoF: mean 1, median 0.45, 1 %% beyond 6.63): snapped mean %.1f median "
      "%.2f, %.1f %% beyond; unsnapped mean %.1f median %.2f, %.1f %% beyond\n",
      mean(occ_nees_snapped), median(occ_nees_snapped), 100 * beyond99(occ_nees_snapped, 1),
      mean(occ_nees_free), median(occ_nees_free), 100 * beyond99(occ_nees_free, 1));
  std::printf("colour: endpoint to the GT plane median %.1f mm p90 %.1f mm over %zu endpoints\n",
              median(col_mm), percentile(col_mm, 0.9), col_mm.size());

  // What is achieved (see the printout), with margins, so a regression fails.
  ASSERT_EQ(frames, 39);
  EXPECT_GE(count[LineType::kOccluding], 12 * frames);    // measured 18.1 per frame
  EXPECT_GE(count[LineType::kIntersection], 8 * frames);  // 12.1
  EXPECT_GE(count[LineType::kColour], 15 * frames);       // 26.6
  EXPECT_GE(snapped, count[LineType::kOccluding] / 6);    // 25 %
  ASSERT_GT(int_dir_deg.size(), 200u);                    // 355
  EXPECT_LE(median(int_dir_deg), 0.3);                    // 0.14 deg
  EXPECT_LE(percentile(int_dir_deg, 0.9), 3.0);           // 1.70 deg
  EXPECT_LE(median(int_pos_mm), 4.0);                     // 2.2 mm
  EXPECT_LE(percentile(int_pos_mm, 0.9), 30.0);           // 15.7 mm
  EXPECT_LE(parallel, n_int / 8);                         // 34 of 470
  EXPECT_LE(median(occ_mm), 2.0);                         // 1.0 mm
  EXPECT_LE(percentile(occ_mm, 0.9), 10.0);               // 5.3 mm
  EXPECT_LE(median(occ_snapped_mm), 1.0);                 // 0.4 mm
  EXPECT_LE(median(occ_tilt_deg), 0.6);                   // 0.27 deg
  EXPECT_LE(percentile(occ_tilt_deg, 0.9), 4.0);          // 1.81 deg
  EXPECT_GE(occ_near, occ_checked * 97 / 100);            // 99.6 %
  EXPECT_LE(median(col_mm), 1.0);                         // 0.1 mm (the plane's own error)
  // Covariances: medians within a factor 2.5 of the ideal; the tails are
  // heavy (segments spanning two surfaces bias planes beyond their
  // covariance), so the share beyond the 99 % bound is only bounded.
  EXPECT_GT(median(int_dir_nees), 1.39 / 2.5);  // 0.87
  EXPECT_LT(median(int_dir_nees), 1.39 * 2.5);
  EXPECT_GT(median(int_end_nees), 1.39 / 2.5);  // 1.83
  EXPECT_LT(median(int_end_nees), 1.39 * 2.5);
  EXPECT_GT(median(occ_nees_free), 0.45 / 2.5);  // 0.35
  EXPECT_LT(median(occ_nees_free), 0.45 * 2.5);
  EXPECT_LT(beyond99(occ_nees_free, 1), 0.06);      // 2.9 %
  EXPECT_GT(median(occ_nees_snapped), 0.45 / 2.5);  // 0.27
  EXPECT_LT(median(occ_nees_snapped), 0.45 * 2.5);
  EXPECT_LT(beyond99(occ_nees_snapped, 1), 0.10);  // 4.5 %
  EXPECT_LT(beyond99(int_dir_nees, 2), 0.35);      // 19.7 %
}
