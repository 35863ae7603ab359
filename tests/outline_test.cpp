// Segment outlines: hand-built label images with known answers, lifting onto
// known planes, exact coverage of the triangulation, degenerate inputs, and
// the outlines of synthetic frames segmented by PlaneSegmenter.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "core/features/outline.h"
#include "core/features/planes.h"
#include "core/point_cloud.h"
#include "core/synth/sensor.h"
#include "synth_world.h"

using namespace facet;
using namespace facet::features;

namespace {

// Twice the signed shoelace sum in image coordinates (v down): negative for
// counter-clockwise on screen.
double shoelace2(const std::vector<Eigen::Vector2f>& r) {
  double a = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    const Eigen::Vector2f &p = r[i], &q = r[(i + 1) % r.size()];
    a += double(p.x()) * q.y() - double(q.x()) * p.y();
  }
  return a;
}

// A fronto-parallel plane at depth z (normal towards the camera).
PlaneSegment frontoParallel(double z_m) {
  PlaneSegment p;
  p.n_camera = Eigen::Vector3d(0, 0, -1);
  p.rho_m = -z_m;
  return p;
}

// A segmentation of `size` with `count` segments drawn by `label(u, v)`;
// pixel_count and bbox_px are filled in from the labels, as PlaneSegmenter does.
PlaneSegmentation makeSegmentation(cv::Size size, int count, const std::function<int(int, int)>& label,
                                   const PlaneSegment& plane = frontoParallel(2.0)) {
  PlaneSegmentation seg;
  seg.labels.create(size, CV_32SC1);
  seg.segments.assign(size_t(count), plane);
  for (PlaneSegment& s : seg.segments) s.bbox_px = Eigen::Vector4i(size.width, size.height, -1, -1);
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) {
      const int l = label(u, v);
      seg.labels.at<int32_t>(v, u) = l;
      if (l < 0 || l >= count) continue;  // labels beyond the list are left for the builder to ignore
      PlaneSegment& s = seg.segments[size_t(l)];
      ++s.pixel_count;
      s.bbox_px = Eigen::Vector4i(std::min(s.bbox_px[0], u), std::min(s.bbox_px[1], v),
                                  std::max(s.bbox_px[2], u), std::max(s.bbox_px[3], v));
    }
  return seg;
}

PinholeIntrinsics camera(cv::Size size) {
  PinholeIntrinsics K;
  K.width = size.width, K.height = size.height;
  K.cx = (size.width - 1) / 2.0, K.cy = (size.height - 1) / 2.0;
  return K;
}

// The 2-D position of every vertex of `o` (outer then holes), as indexed by triangles.
std::vector<Eigen::Vector2f> vertices2d(const SegmentOutline& o) {
  std::vector<Eigen::Vector2f> v = o.outer_px;
  for (const auto& h : o.holes_px) v.insert(v.end(), h.begin(), h.end());
  return v;
}

// Twice the signed area of triangle t in image coordinates (< 0: counter-clockwise on screen).
double triangle2(const std::vector<Eigen::Vector2f>& v, const SegmentOutline& o, size_t t) {
  const Eigen::Vector2f &a = v[o.triangles[t]], &b = v[o.triangles[t + 1]], &c = v[o.triangles[t + 2]];
  return double(b.x() - a.x()) * (c.y() - a.y()) - double(b.y() - a.y()) * (c.x() - a.x());
}

double polygonAreaPx(const SegmentOutline& o) {
  double a = -shoelace2(o.outer_px) / 2;
  for (const auto& h : o.holes_px) a -= shoelace2(h) / 2;
  return a;
}

double trianglesAreaPx(const SegmentOutline& o) {
  const auto v = vertices2d(o);
  double a = 0;
  for (size_t t = 0; t < o.triangles.size(); t += 3) a -= triangle2(v, o, t) / 2;
  return a;
}

double perimeterPx(const SegmentOutline& o) {
  double p = 0;
  auto ring = [&](const std::vector<Eigen::Vector2f>& r) {
    for (size_t i = 0; i < r.size(); ++i) p += (r[(i + 1) % r.size()] - r[i]).norm();
  };
  ring(o.outer_px);
  for (const auto& h : o.holes_px) ring(h);
  return p;
}

// Per sample point (pixel (u, v) + d, image coordinates), how many triangles
// of `o` contain it (strictly).
cv::Mat coverage(const SegmentOutline& o, cv::Size size, const Eigen::Vector2d& d) {
  const auto v = vertices2d(o);
  cv::Mat count = cv::Mat::zeros(size, CV_32SC1);
  for (size_t t = 0; t < o.triangles.size(); t += 3) {
    const Eigen::Vector2d a = v[o.triangles[t]].cast<double>(), b = v[o.triangles[t + 1]].cast<double>(),
                          c = v[o.triangles[t + 2]].cast<double>();
    const Eigen::Vector2d lo = a.cwiseMin(b).cwiseMin(c) - d, hi = a.cwiseMax(b).cwiseMax(c) - d;
    auto side = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& x) {
      return (q.x() - p.x()) * (x.y() - p.y()) - (q.y() - p.y()) * (x.x() - p.x());
    };
    for (int pv = std::max(0, int(std::floor(lo.y())));
         pv <= std::min(size.height - 1, int(std::ceil(hi.y()))); ++pv)
      for (int pu = std::max(0, int(std::floor(lo.x())));
           pu <= std::min(size.width - 1, int(std::ceil(hi.x()))); ++pu) {
        const Eigen::Vector2d x = Eigen::Vector2d(pu, pv) + d;
        count.at<int32_t>(pv, pu) +=
            side(a, b, x) < 0 && side(b, c, x) < 0 && side(c, a, x) < 0;  // CCW on screen
      }
  }
  return count;
}

// Per sample point, whether it is inside the outer polygon and outside the
// holes (even-odd rule over all rings, row by row).
cv::Mat insidePolygons(const SegmentOutline& o, cv::Size size, const Eigen::Vector2d& d) {
  cv::Mat in = cv::Mat::zeros(size, CV_8UC1);
  std::vector<double> xs;
  for (int pv = 0; pv < size.height; ++pv) {
    const double y = pv + d.y();
    xs.clear();
    auto crossings = [&](const std::vector<Eigen::Vector2f>& r) {
      for (size_t i = 0; i < r.size(); ++i) {
        const Eigen::Vector2d a = r[i].cast<double>(), b = r[(i + 1) % r.size()].cast<double>();
        if ((a.y() > y) != (b.y() > y)) xs.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
      }
    };
    crossings(o.outer_px);
    for (const auto& h : o.holes_px) crossings(h);
    std::sort(xs.begin(), xs.end());
    for (int pu = 0; pu < size.width; ++pu)
      in.at<uint8_t>(pv, pu) =
          (std::lower_bound(xs.begin(), xs.end(), pu + d.x()) - xs.begin()) % 2 ? 255 : 0;
  }
  return in;
}

// Checks the triangulation of `o` against the pixels of `inside` (CV_8UC1):
// every triangle counter-clockwise on screen (and, when asked, its centroid
// in the mask), and every pixel, sampled off-centre, covered exactly once
// when it is in the mask and never when it is not. Exact for simplify_px = 0
// (the 1/32 px moves at diagonal contacts stay clear of the samples).
void expectExactCoverage(const SegmentOutline& o, const cv::Mat& inside, bool centroids_in_mask = true) {
  const auto v = vertices2d(o);
  for (size_t t = 0; t < o.triangles.size(); t += 3) {
    ASSERT_LT(triangle2(v, o, t), 0) << "triangle " << t / 3 << " not counter-clockwise on screen";
    const Eigen::Vector2f g = (v[o.triangles[t]] + v[o.triangles[t + 1]] + v[o.triangles[t + 2]]) / 3;
    const int gu = int(std::lround(g.x())), gv = int(std::lround(g.y()));
    if (!centroids_in_mask) continue;
    ASSERT_TRUE(gu >= 0 && gv >= 0 && gu < inside.cols && gv < inside.rows && inside.at<uint8_t>(gv, gu))
        << "centroid of triangle " << t / 3 << " at (" << g.x() << ", " << g.y() << ") outside the segment";
  }
  const cv::Mat count =
      coverage(o, inside.size(), Eigen::Vector2d(0.1234, 0.0567));  // off lattice lines, diagonals
  cv::Mat want;
  cv::Mat(inside / 255).convertTo(want, CV_32SC1);
  EXPECT_EQ(cv::countNonZero(count != want), 0) << "pixels covered other than once inside / never outside";
}

// For simplified outlines: sample points covered once when inside the outer
// polygon and outside every hole, never otherwise.
int coverageMismatches(const SegmentOutline& o, cv::Size size) {
  int wrong = 0;
  for (const Eigen::Vector2d& d : {Eigen::Vector2d(-0.3123, -0.2044), Eigen::Vector2d(0.2877, 0.1956)}) {
    cv::Mat want;
    cv::Mat(insidePolygons(o, size, d) / 255).convertTo(want, CV_32SC1);
    wrong += cv::countNonZero(coverage(o, size, d) != want);
  }
  return wrong;
}

const OutlineOptions kExact = [] {
  OutlineOptions o;
  o.simplify_px = 0;
  o.min_hole_px = 0;
  return o;
}();

}  // namespace

TEST(OutlineBuilder, RejectsBadOptionsAndCameras) {
  using Edit = std::function<void(OutlineOptions&)>;
  const std::vector<Edit> edits = {
      [](OutlineOptions& o) { o.simplify_px = -1; }, [](OutlineOptions& o) { o.simplify_px = NAN; },
      [](OutlineOptions& o) { o.min_hole_px = -1; }, [](OutlineOptions& o) { o.max_depth_m = 0; },
      [](OutlineOptions& o) { o.max_depth_m = INFINITY; }};
  for (const Edit& bad : edits) {
    OutlineOptions o;
    bad(o);
    EXPECT_THROW(o.Check(), std::invalid_argument);
    EXPECT_THROW(OutlineBuilder(PinholeIntrinsics{}, o), std::invalid_argument);
  }
  OutlineOptions{}.Check();
  PinholeIntrinsics K;
  K.fx = 0;
  EXPECT_THROW(OutlineBuilder{K}, std::invalid_argument);
  K = PinholeIntrinsics{};
  K.width = 0;
  EXPECT_THROW(OutlineBuilder{K}, std::invalid_argument);
}

TEST(OutlineBuilder, RectangleHasFourCornersAndItsPixelArea) {
  const cv::Size size(64, 48);
  // 20 x 10 pixels, u in [10, 29], v in [5, 14].
  const PlaneSegmentation seg =
      makeSegmentation(size, 1, [](int u, int v) { return u >= 10 && u < 30 && v >= 5 && v < 15 ? 0 : -1; });
  OutlineBuilder b(camera(size));
  std::vector<SegmentOutline> out;
  b.run(seg, &out);
  ASSERT_EQ(out.size(), 1u);
  const SegmentOutline& o = out[0];
  ASSERT_EQ(o.outer_px.size(), 4u);
  EXPECT_TRUE(o.holes_px.empty());
  EXPECT_EQ(o.components, 1);
  EXPECT_EQ(o.component_pixels, 200);
  EXPECT_DOUBLE_EQ(shoelace2(o.outer_px), -400);  // counter-clockwise on screen, 200 px
  for (const Eigen::Vector2f& p : o.outer_px) {
    EXPECT_TRUE(p.x() == 9.5f || p.x() == 29.5f) << p.transpose();
    EXPECT_TRUE(p.y() == 4.5f || p.y() == 14.5f) << p.transpose();
  }
  EXPECT_EQ(o.triangles.size(), 6u);
  EXPECT_NEAR(trianglesAreaPx(o), 200, 1e-9);
  expectExactCoverage(o, seg.labels == 0);
}

TEST(OutlineBuilder, SquareWithHoleAndFilledSmallHole) {
  const cv::Size size(80, 70);
  // 40 x 40 square at (10, 10) with a 20 x 20 hole at (20, 20); a second square
  // (a second segment) at (52, 10) has a 10 x 10 hole, below min_hole_px.
  const PlaneSegmentation seg = makeSegmentation(size, 2, [](int u, int v) {
    if (u >= 10 && u < 50 && v >= 10 && v < 50) return u >= 20 && u < 40 && v >= 20 && v < 40 ? -1 : 0;
    if (u >= 52 && u < 76 && v >= 10 && v < 34) return u >= 58 && u < 68 && v >= 15 && v < 25 ? -1 : 1;
    return -1;
  });
  OutlineBuilder b(camera(size));
  std::vector<SegmentOutline> out;
  b.run(seg, &out);
  ASSERT_EQ(out.size(), 2u);
  ASSERT_EQ(out[0].holes_px.size(), 1u);
  EXPECT_EQ(out[0].outer_px.size(), 4u);
  EXPECT_EQ(out[0].holes_px[0].size(), 4u);
  EXPECT_DOUBLE_EQ(shoelace2(out[0].outer_px), -2 * 1600.0);
  EXPECT_DOUBLE_EQ(shoelace2(out[0].holes_px[0]), 2 * 400.0);  // clockwise on screen
  EXPECT_EQ(out[0].component_pixels, 1200);
  EXPECT_NEAR(polygonAreaPx(out[0]), 1200, 1e-9);
  EXPECT_NEAR(trianglesAreaPx(out[0]), 1200, 1e-9);
  EXPECT_EQ(out[0].vertices_camera_m.size(), 8u);
  expectExactCoverage(out[0], seg.labels == 0);
  // The small hole is filled: the outline covers 24 x 24 px.
  EXPECT_TRUE(out[1].holes_px.empty());
  EXPECT_EQ(out[1].outer_px.size(), 4u);
  EXPECT_EQ(out[1].component_pixels, 24 * 24 - 100);
  EXPECT_NEAR(trianglesAreaPx(out[1]), 24 * 24, 1e-9);
  // ... unless holes that small are kept.
  OutlineOptions keep;
  keep.min_hole_px = 100;
  OutlineBuilder(camera(size), keep).run(seg, &out);
  ASSERT_EQ(out[1].holes_px.size(), 1u);
  EXPECT_NEAR(trianglesAreaPx(out[1]), 24 * 24 - 100, 1e-9);
  expectExactCoverage(out[1], seg.labels == 1);
}

TEST(OutlineBuilder, LShapeAndTwoComponents) {
  const cv::Size size(60, 60);
  // L: a 30 x 10 bar along the bottom and a 10 x 30 bar up the left side (500 px);
  // segment 1: a 12 x 12 square and a 5 x 5 square apart from it.
  const PlaneSegmentation seg = makeSegmentation(size, 2, [](int u, int v) {
    if ((u >= 5 && u < 35 && v >= 25 && v < 35) || (u >= 5 && u < 15 && v >= 5 && v < 35)) return 0;
    if ((u >= 40 && u < 52 && v >= 40 && v < 52) || (u >= 40 && u < 45 && v >= 5 && v < 10)) return 1;
    return -1;
  });
  OutlineBuilder b(camera(size));
  std::vector<SegmentOutline> out;
  b.run(seg, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].outer_px.size(), 6u);
  EXPECT_EQ(out[0].components, 1);
  EXPECT_DOUBLE_EQ(shoelace2(out[0].outer_px), -2 * 500.0);
  EXPECT_EQ(out[0].triangles.size(), 3u * 4);
  EXPECT_NEAR(trianglesAreaPx(out[0]), 500, 1e-9);
  expectExactCoverage(out[0], seg.labels == 0);
  // The largest component is outlined; both are counted.
  EXPECT_EQ(out[1].components, 2);
  EXPECT_EQ(out[1].component_pixels, 144);
  EXPECT_EQ(out[1].outer_px.size(), 4u);
  for (const Eigen::Vector2f& p : out[1].outer_px) EXPECT_GT(p.y(), 39);
  EXPECT_NEAR(trianglesAreaPx(out[1]), 144, 1e-9);
}

TEST(OutlineBuilder, ThinShapesKeepTheirArea) {
  const cv::Size size(100, 80);
  // 0: one pixel; 1: a 1 x 60 px line; 2: a diagonal chain of 30 pixels
  // (8-connected: one component); 3: a 2-px-wide ring with a hole of 400 px.
  const PlaneSegmentation seg = makeSegmentation(size, 4, [](int u, int v) {
    if (u == 3 && v == 3) return 0;
    if (u == 6 && v >= 2 && v < 62) return 1;
    if (u >= 10 && u < 40 && v == u - 5) return 2;
    if (u >= 50 && u < 74 && v >= 40 && v < 64 && !(u >= 52 && u < 72 && v >= 42 && v < 62)) return 3;
    return -1;
  });
  OutlineBuilder b(camera(size));
  std::vector<SegmentOutline> out;
  b.run(seg, &out);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].outer_px.size(), 4u);
  EXPECT_NEAR(trianglesAreaPx(out[0]), 1, 1e-9);
  EXPECT_EQ(out[1].outer_px.size(), 4u);
  EXPECT_NEAR(trianglesAreaPx(out[1]), 60, 1e-9);
  EXPECT_EQ(out[2].components, 1);
  EXPECT_EQ(out[2].component_pixels, 30);
  // Its pixels touch diagonally: each contact corner moves 1/32 px into the
  // background on both passes, adding at most 1/32 px times the perimeter.
  EXPECT_GE(trianglesAreaPx(out[2]), 30 * 0.97);
  EXPECT_LE(trianglesAreaPx(out[2]), 30 * 1.03 + perimeterPx(out[2]) / 32);
  EXPECT_EQ(out[3].holes_px.size(), 1u);
  EXPECT_NEAR(polygonAreaPx(out[3]), 24 * 24 - 400, 0.03 * 576);
  EXPECT_NEAR(trianglesAreaPx(out[3]), polygonAreaPx(out[3]), 1e-9);
  for (const SegmentOutline& o : out) EXPECT_GT(o.area_m2, 0);
  // Exact polygons: the diagonal chain is a staircase touching itself at
  // its corners, and still covered exactly (its thin triangles at the
  // contacts may have their centroids outside the pixels).
  OutlineBuilder(camera(size), kExact).run(seg, &out);
  for (int s = 0; s < 4; ++s) expectExactCoverage(out[size_t(s)], seg.labels == s, s != 2);
}

TEST(OutlineBuilder, SegmentsTouchingTheBorderAndIslandsInHoles) {
  const cv::Size size(40, 30);
  // 0: every pixel of the image but a 10 x 10 hole (which holds an island,
  // segment 0's second component); then the same with a wrong bbox.
  auto label = [](int u, int v) {
    if (u >= 10 && u < 30 && v >= 5 && v < 20) return u >= 18 && u < 21 && v >= 10 && v < 13 ? 0 : -1;
    return 0;
  };
  PlaneSegmentation seg = makeSegmentation(size, 1, label);
  OutlineBuilder b(camera(size));
  std::vector<SegmentOutline> out;
  b.run(seg, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].components, 2);
  EXPECT_EQ(out[0].component_pixels, 1200 - 300);
  ASSERT_EQ(out[0].outer_px.size(), 4u);
  for (const Eigen::Vector2f& p : out[0].outer_px) {
    EXPECT_TRUE(p.x() == -0.5f || p.x() == 39.5f);
    EXPECT_TRUE(p.y() == -0.5f || p.y() == 29.5f);
  }
  ASSERT_EQ(out[0].holes_px.size(), 1u);
  EXPECT_NEAR(trianglesAreaPx(out[0]), 900, 1e-9);
  cv::Mat component = seg.labels == 0;
  component(cv::Rect(18, 10, 3, 3)).setTo(0);  // the island is not outlined
  expectExactCoverage(out[0], component);
  // A bbox missing pixels, or none at all, is noticed through pixel_count.
  for (const Eigen::Vector4i& bbox : {Eigen::Vector4i(5, 5, 8, 8), Eigen::Vector4i(0, 0, -1, -1),
                                      Eigen::Vector4i(-100, -100, 1000, 1000)}) {
    seg.segments[0].bbox_px = bbox;
    b.run(seg, &out);
    EXPECT_EQ(out[0].component_pixels, 900);
    EXPECT_NEAR(trianglesAreaPx(out[0]), 900, 1e-9);
  }
}

TEST(OutlineBuilder, RandomBlobsAreCoveredExactly) {
  const cv::Size size(160, 120);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  OutlineOptions all_holes;  // simplified, but no hole filled: areas comparable with the pixels
  all_holes.min_hole_px = 0;
  OutlineBuilder exact(camera(size), kExact), simplified(camera(size), all_holes);
  std::vector<SegmentOutline> out;
  double worst_simplified = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // Discs added and removed at random, plus salt noise: holes, islands,
    // pinch points, one-pixel necks.
    cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
    for (int k = 0; k < 12; ++k)
      cv::circle(m, cv::Point(int(U(rng) * size.width), int(U(rng) * size.height)), int(3 + U(rng) * 30),
                 cv::Scalar(k % 3 == 2 ? 0 : 1), cv::FILLED);
    for (int k = 0; k < 300; ++k) m.at<uint8_t>(int(U(rng) * size.height), int(U(rng) * size.width)) ^= 1;
    const PlaneSegmentation seg =
        makeSegmentation(size, 1, [&](int u, int v) { return m.at<uint8_t>(v, u) ? 0 : -1; });
    if (seg.segments[0].pixel_count == 0) continue;
    exact.run(seg, &out);
    cv::Mat cc, stats, centroids;
    const int n = cv::connectedComponentsWithStats(m, cc, stats, centroids, 8, CV_32S);
    EXPECT_EQ(out[0].components, n - 1);
    int largest = 1;
    for (int c = 2; c < n; ++c)
      if (stats.at<int>(c, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = c;
    EXPECT_EQ(out[0].component_pixels, stats.at<int>(largest, cv::CC_STAT_AREA));
    if (out[0].component_pixels != stats.at<int>(largest, cv::CC_STAT_AREA)) continue;  // tie of sizes
    expectExactCoverage(out[0], cc == largest, false);  // diagonal contacts: thin triangles
    EXPECT_GE(trianglesAreaPx(out[0]), out[0].component_pixels - 1e-6);
    EXPECT_LE(trianglesAreaPx(out[0]), out[0].component_pixels + perimeterPx(out[0]) / 32);
    // Simplified: the triangles cover the simplified polygon minus its holes,
    // exactly (rings kept simple and disjoint).
    simplified.run(seg, &out);
    const double poly = polygonAreaPx(out[0]), tri = trianglesAreaPx(out[0]);
    worst_simplified = std::max(worst_simplified, std::abs(tri - poly) / poly);
    EXPECT_NEAR(tri, poly, 1e-6 * poly) << "trial " << trial;
    EXPECT_EQ(coverageMismatches(out[0], size), 0) << "trial " << trial;
    // Each ring's area within 3 % of its exact one.
    double rings_area = -shoelace2(out[0].outer_px) / 2;
    for (const auto& h : out[0].holes_px) rings_area += shoelace2(h) / 2;
    EXPECT_NEAR(poly, out[0].component_pixels, 0.031 * rings_area + perimeterPx(out[0]) / 32)
        << "trial " << trial;
  }
  std::printf("random blobs, simplified: worst |triangles - polygon| / polygon area %.2e\n",
              worst_simplified);
}

TEST(OutlineBuilder, LiftsOntoThePlane) {
  const cv::Size size(640, 480);
  const PinholeIntrinsics K = camera(size);
  auto label = [](int u, int v) { return u >= 100 && u < 400 && v >= 50 && v < 300 ? 0 : -1; };
  std::vector<SegmentOutline> out;
  OutlineBuilder b(K);
  // Fronto-parallel at z = 2 m: every pixel is (z / f)^2 square metres.
  b.run(makeSegmentation(size, 1, label, frontoParallel(2.0)), &out);
  const double expected = 300.0 * 250.0 * (2.0 / K.fx) * (2.0 / K.fy);
  EXPECT_NEAR(out[0].area_m2, expected, 0.01 * expected);
  for (const Eigen::Vector3f& p : out[0].vertices_camera_m) EXPECT_NEAR(p.z(), 2.0f, 1e-6f);
  // Tilted by 50 deg: vertices on the plane, front faces towards the camera,
  // and the area equal to sum over pixels of z^3 / (|rho| fx fy).
  PlaneSegment tilted;
  tilted.n_camera = Eigen::Vector3d(std::sin(50 * M_PI / 180), 0, -std::cos(50 * M_PI / 180));
  tilted.rho_m = -2.5;
  b.run(makeSegmentation(size, 1, label, tilted), &out);
  double analytic = 0;
  for (int v = 50; v < 300; ++v)
    for (int u = 100; u < 400; ++u) {
      const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1);
      const double z = tilted.rho_m / tilted.n_camera.dot(ray);
      analytic += z * z * z / (std::abs(tilted.rho_m) * K.fx * K.fy);
    }
  EXPECT_NEAR(out[0].area_m2, analytic, 0.002 * analytic);
  for (const Eigen::Vector3f& p : out[0].vertices_camera_m)
    EXPECT_NEAR(tilted.n_camera.dot(p.cast<double>()), tilted.rho_m, 1e-5);
  const auto& V = out[0].vertices_camera_m;
  for (size_t t = 0; t < out[0].triangles.size(); t += 3) {
    const Eigen::Vector3f a = V[out[0].triangles[t]], b3 = V[out[0].triangles[t + 1]],
                          c = V[out[0].triangles[t + 2]];
    EXPECT_LT((b3 - a).cross(c - a).dot(a), 0) << "front face away from the camera";
  }
  // A floor 1 m below the camera, seen up to the horizon and beyond: rays
  // that miss it are clamped to max_depth_m, nothing is NaN.
  PlaneSegment floor;
  floor.n_camera = Eigen::Vector3d(0, -1, 0);
  floor.rho_m = -1;
  OutlineOptions o;
  o.max_depth_m = 8;
  OutlineBuilder(K, o).run(
      makeSegmentation(
          size, 1, [](int u, int v) { return v >= 200 && v < 400 && u >= 10 && u < 600 ? 0 : -1; }, floor),
      &out);
  ASSERT_FALSE(out[0].vertices_camera_m.empty());
  for (const Eigen::Vector3f& p : out[0].vertices_camera_m) {
    EXPECT_TRUE(p.allFinite());
    EXPECT_GT(p.z(), 0);
    EXPECT_LE(p.z(), 8.0f + 1e-5f);
  }
  EXPECT_TRUE(std::isfinite(out[0].area_m2));
  EXPECT_GT(out[0].area_m2, 0);
}

TEST(OutlineBuilder, DegenerateInputs) {
  const cv::Size size(32, 24);
  OutlineBuilder b(camera(size));
  std::vector<SegmentOutline> out(3);
  // No segments: no outlines, whatever the labels.
  b.run(PlaneSegmentation{}, &out);
  EXPECT_TRUE(out.empty());
  // A segment without pixels.
  PlaneSegmentation seg = makeSegmentation(size, 2, [](int u, int v) { return u < 4 && v < 4 ? 0 : -1; });
  b.run(seg, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].components, 0);
  EXPECT_TRUE(out[1].outer_px.empty() && out[1].triangles.empty() && out[1].vertices_camera_m.empty());
  EXPECT_EQ(out[1].area_m2, 0);
  EXPECT_EQ(out[0].component_pixels, 16);
  // Labels of another size or type than the camera's.
  PlaneSegmentation wrong = makeSegmentation(cv::Size(16, 12), 1, [](int, int) { return 0; });
  EXPECT_THROW(b.run(wrong, &out), std::invalid_argument);
  seg.labels.convertTo(wrong.labels, CV_16SC1);
  EXPECT_THROW(b.run(wrong, &out), std::invalid_argument);
  EXPECT_THROW(b.run(seg, nullptr), std::invalid_argument);
  // Labels beyond the segment list and a segment that is the whole image.
  seg = makeSegmentation(size, 1, [](int u, int) { return u < 16 ? 0 : 7; });
  seg.labels.setTo(0);
  seg.segments[0].pixel_count = size.area();
  b.run(seg, &out);
  EXPECT_NEAR(trianglesAreaPx(out[0]), size.area(), 1e-9);
  // A plane through the camera centre, and a NaN plane: clamped, finite.
  for (const double rho : {0.0, double(NAN)}) {
    seg.segments[0].rho_m = rho;
    b.run(seg, &out);
    for (const Eigen::Vector3f& p : out[0].vertices_camera_m) EXPECT_TRUE(p.allFinite());
    EXPECT_TRUE(std::isfinite(out[0].area_m2));
  }
}

// The area on the plane of the pixels an outline stands for: the largest
// 8-connected component of the segment plus its holes smaller than
// min_hole_px, each pixel dA = z^3 / (|rho| fx fy) (as PlaneSegment::area_m2).
// Returns -1 when two components tie for the largest.
double regionAreaM2(const PlaneSegmentation& seg, int s, const PinholeIntrinsics& K, int min_hole_px) {
  cv::Mat cc, stats, centroids;
  const int n = cv::connectedComponentsWithStats(seg.labels == s, cc, stats, centroids, 8, CV_32S);
  int largest = 1, ties = 0;
  for (int c = 2; c < n; ++c)
    if (stats.at<int>(c, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = c;
  for (int c = 1; c < n; ++c)
    ties += stats.at<int>(c, cv::CC_STAT_AREA) == stats.at<int>(largest, cv::CC_STAT_AREA);
  if (ties > 1) return -1;
  cv::Mat region = cc == largest, bg, bg_stats;
  const int nb = cv::connectedComponentsWithStats(~region, bg, bg_stats, centroids, 4, CV_32S);
  for (int c = 1; c < nb; ++c) {  // background not touching the border is a hole
    const int x = bg_stats.at<int>(c, cv::CC_STAT_LEFT), y = bg_stats.at<int>(c, cv::CC_STAT_TOP);
    if (x > 0 && y > 0 && x + bg_stats.at<int>(c, cv::CC_STAT_WIDTH) < K.width &&
        y + bg_stats.at<int>(c, cv::CC_STAT_HEIGHT) < K.height &&
        bg_stats.at<int>(c, cv::CC_STAT_AREA) < min_hole_px)
      region.setTo(255, bg == c);
  }
  const PlaneSegment& p = seg.segments[size_t(s)];
  double area = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u)
      if (region.at<uint8_t>(v, u)) {
        const double z = p.rho_m / p.n_camera.dot(Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1));
        area += z * z * z / (std::abs(p.rho_m) * K.fx * K.fy);
      }
  return area;
}

TEST(OutlineBuilder, OutlinesOfSyntheticFramesMatchTheSegmentAreas) {
  const test::SynthWorld& w = test::synthWorld();
  synth::SensorModel s;  // 640 x 480, full noise
  RgbdCalibration calib;
  calib.depth = calib.color = s.K;
  calib.depth_units_per_m = s.depth_units_per_m;
  const BackProjector bp(calib);
  PlaneSegmenter segmenter(s.K);
  OutlineBuilder builder(s.K);
  OrganizedCloud cloud;
  PlaneSegmentation seg;
  std::vector<SegmentOutline> out;
  std::vector<double> err_region, err_segment, err_whole, ms_per_frame;
  size_t vertices = 0, triangles = 0, segments = 0, holes = 0, multi = 0;
  int bad_winding = 0, degenerate = 0, non_finite = 0;
  const int places = std::min<int>(5, int(w.plan.places.size()) - 1);
  for (int place = 1; place <= places; ++place) {
    const synth::SensorFrame f =
        synth::renderSensorFrame(w.scene, w.bvh, w.pose(place), s, uint64_t(100 + place), 2);
    bp.run(f.depth_raw, &cloud);
    segmenter.run(cloud, &seg);
    builder.run(seg, &out);  // warm the buffers
    double best_ms = 1e9;    // the machine is shared: best of 3 batches
    for (int batch = 0; batch < 3; ++batch) {
      const int reps = 10;
      const auto t0 = std::chrono::steady_clock::now();
      for (int r = 0; r < reps; ++r) builder.run(seg, &out);
      best_ms = std::min(
          best_ms,
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / reps);
    }
    ms_per_frame.push_back(best_ms);
    ASSERT_EQ(out.size(), seg.segments.size());
    for (size_t i = 0; i < out.size(); ++i) {
      const SegmentOutline& o = out[i];
      const PlaneSegment& p = seg.segments[i];
      ++segments;
      vertices += o.vertices_camera_m.size(), triangles += o.triangles.size() / 3, holes += o.holes_px.size();
      multi += o.components > 1;
      EXPECT_GE(o.components, 1);
      const auto v2 = vertices2d(o);
      const auto& V = o.vertices_camera_m;
      for (const Eigen::Vector3f& q : V) non_finite += !q.allFinite();
      for (size_t t = 0; t < o.triangles.size(); t += 3) {
        const Eigen::Vector3f a = V[o.triangles[t]], b = V[o.triangles[t + 1]], c = V[o.triangles[t + 2]];
        const Eigen::Vector3f normal = (b - a).cross(c - a);
        bad_winding += !(normal.dot(a) < 0);
        // Vertices are on a 1/32 px lattice: a non-degenerate triangle has 2 A >= 1/1024 px^2.
        degenerate += !(triangle2(v2, o, t) <= -1.0 / 1024 + 1e-9) || !(normal.norm() > 0);
      }
      const double region = regionAreaM2(seg, int(i), s.K, builder.options().min_hole_px);
      if (region > 0) err_region.push_back((o.area_m2 - region) / region);
      err_segment.push_back((o.area_m2 - p.area_m2) / p.area_m2);
      if (o.component_pixels >= 0.95 * p.pixel_count) err_whole.push_back(err_segment.back());
    }
  }
  auto at = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
  };
  auto absAt = [&](std::vector<double> v, double q) {
    for (double& e : v) e = std::abs(e);
    return at(v, q);
  };
  auto report = [&](const char* what, const std::vector<double>& e) {
    std::printf(
        "  %-52s %3zu: signed min %+6.1f %%, median %+5.1f %%, max %+6.1f %%; |error| median %4.1f %%, "
        "p90 %4.1f %%\n",
        what, e.size(), 100 * at(e, 0), 100 * at(e, 0.5), 100 * at(e, 1), 100 * absAt(e, 0.5),
        100 * absAt(e, 0.9));
  };
  std::printf(
      "outlines: %zu segments in %d frames, %.1f vertices and %.1f triangles per segment, %zu holes kept, "
      "%zu segments with > 1 component\n",
      segments, places, double(vertices) / segments, double(triangles) / segments, holes, multi);
  std::printf("time per frame (one thread, %.1f segments): median %.3f ms, max %.3f ms\n",
              double(segments) / places, at(ms_per_frame, 0.5), at(ms_per_frame, 1));
  std::printf("3-D outline area, relative error against\n");
  report("the area of the pixels it stands for", err_region);
  report("PlaneSegment::area_m2, all segments", err_segment);
  report("PlaneSegment::area_m2, largest component >= 95 %", err_whole);
  ASSERT_GT(segments, 20u);
  EXPECT_EQ(non_finite, 0);
  EXPECT_EQ(bad_winding, 0);
  EXPECT_EQ(degenerate, 0);
  // Measured: against the pixels it stands for, |error| median 0.4 %, max
  // 2.7 % (simplification, each ring's area within 3 %). Against the
  // segment's own area: median 1.3 %, p90 7 %, max 27 % where the largest
  // component is nearly all the segment (filled holes: pixels of the plane
  // without depth or claimed by no segment); fragmented segments (most have
  // speckle components, some are split in two) lose the other parts, down
  // to -72 %, so those are reported only.
  ASSERT_GT(err_region.size(), 20u);
  EXPECT_LE(absAt(err_region, 0.5), 0.01);
  EXPECT_LE(absAt(err_region, 1.0), 0.05);
  ASSERT_GT(err_whole.size(), 10u);
  EXPECT_LE(absAt(err_whole, 0.5), 0.05);
  EXPECT_LE(absAt(err_whole, 0.9), 0.15);
  EXPECT_LE(absAt(err_segment, 0.5), 0.10);
}
