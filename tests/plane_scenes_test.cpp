// Planar surface segmentation on hand-built scenes: a door-frame jamb and a
// bookcase back within the noise of their wall (the step split), and
// degenerate inputs. (The synthetic ground-truth scoring is planes_test.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/depth_noise.h"
#include "core/features/planes.h"
#include "core/point_cloud.h"

using namespace facet;
using namespace facet::features;

namespace {

// The hand-built scenes' calibration: depth and colour share the default
// intrinsics, depth in units of 0.2 mm.
RgbdCalibration sceneCalibration() {
  RgbdCalibration calib;
  calib.depth = calib.color = PinholeIntrinsics{};
  calib.depth_units_per_m = 5000;
  return calib;
}

// The organised cloud of a scene's depth image under sceneCalibration().
OrganizedCloud sceneCloud(const cv::Mat& depth) {
  OrganizedCloud cloud;
  BackProjector(sceneCalibration()).run(depth, &cloud);
  return cloud;
}

// A wall 3.4 m away facing the camera with a door-frame jamb 10 px wide and
// 2 cm proud of it: one pixel's noise there is 2 cm, so only the step split
// (4 x 4 px block means) finds the jamb, and only with its other colour.
struct JambScene {
  cv::Mat depth, colour_two, colour_one;
  static constexpr int u0 = 301, u1 = 311;  // the jamb's columns [u0, u1)
};

JambScene jambScene(const PinholeIntrinsics& K, double units_per_m) {
  const DepthNoiseModel noise(K);
  JambScene j;
  j.depth.create(K.height, K.width, CV_16UC1);
  std::mt19937 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const double z = u >= JambScene::u0 && u < JambScene::u1 ? 3.38 : 3.40;
      j.depth.at<uint16_t>(v, u) = uint16_t(std::lround((z + noise.sigmaZ(z) * unit(rng)) * units_per_m));
    }
  j.colour_one = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(200, 200, 200));
  j.colour_two = j.colour_one.clone();
  j.colour_two.colRange(JambScene::u0, JambScene::u1).setTo(cv::Scalar(120, 150, 180));
  return j;
}

// The segment holding most of the jamb's pixels, and how many of its pixels are on the jamb.
std::pair<int, int> jambSegment(const PlaneSegmentation& out) {
  std::map<int, int> on;
  for (int v = 0; v < out.labels.rows; ++v)
    for (int u = JambScene::u0; u < JambScene::u1; ++u)
      if (out.labels.at<int32_t>(v, u) >= 0) ++on[out.labels.at<int32_t>(v, u)];
  std::pair<int, int> best{-1, 0};
  for (const auto& [l, n] : on)
    if (n > best.second) best = {l, n};
  return best;
}

TEST(PlaneSegmenter, StepSplitFindsADoorFrameWithinOnePixelsNoiseOfItsWall) {
  const PinholeIntrinsics K;
  const JambScene scene = jambScene(K, sceneCalibration().depth_units_per_m);
  const OrganizedCloud cloud = sceneCloud(scene.depth);
  PlaneSegmentation out;
  PlaneSegmenter seg(K);
  seg.run(cloud, scene.colour_two, &out);
  const auto [jamb, on_jamb] = jambSegment(out);
  ASSERT_GE(jamb, 0);
  const PlaneSegment& j = out.segments[size_t(jamb)];
  // Its own segment: mostly the jamb, most of the jamb, parallel to the
  // wall and 2 cm in front of it.
  EXPECT_GT(on_jamb, 0.7 * (JambScene::u1 - JambScene::u0) * K.height);
  EXPECT_GT(on_jamb, 0.8 * j.pixel_count);
  EXPECT_LT(std::acos(std::min(-j.n_camera.z(), 1.0)) * 180 / M_PI, 1.0);
  EXPECT_NEAR(-j.rho_m, 3.38, 0.005);
  EXPECT_TRUE(j.cov_s1_s2_rho.allFinite());
  int wall = -1;
  for (size_t s = 0; s < out.segments.size(); ++s)
    if (out.segments[s].pixel_count > 200000) wall = int(s);
  ASSERT_GE(wall, 0);
  EXPECT_NEAR(-out.segments[size_t(wall)].rho_m, 3.40, 0.002);
  // One colour, no colour image, or the split switched off: a step within
  // the noise is not told from real sensors' terraces, the jamb stays in the wall.
  for (int variant = 0; variant < 3; ++variant) {
    PlaneSegmenterOptions o;
    if (variant == 2) o.step_seed_sigmas = 0;
    PlaneSegmenter plain(K, o);
    plain.run(cloud, variant == 0 ? scene.colour_one : variant == 1 ? cv::Mat() : scene.colour_two, &out);
    const auto [s, n] = jambSegment(out);
    ASSERT_GE(s, 0) << "variant " << variant;
    EXPECT_GT(out.segments[size_t(s)].pixel_count, 200000) << "variant " << variant;
  }
}

// A bookcase at the image's right border in front of a wall 3.4 m away: its
// side and shelves 30 cm proud of the wall enclose three compartments whose
// back stands 2 cm proud of it, within one pixel's noise. Each compartment
// joins the wall's segment (coplanar within the noise), and no block of the
// wall touches it, so only the isolated-part step split
// (plane_step_isolated.cpp) takes the back out of the wall.
struct BookcaseScene {
  cv::Mat depth, colour;
  static constexpr int u_side = 598, u_back = 612, v0 = 60, shelf_px = 12, compartment_px = 96, compartments = 3;
  static bool back(int u, int v) {
    if (u < u_back || v < v0) return false;
    const int k = (v - v0) / (compartment_px + shelf_px), in = (v - v0) % (compartment_px + shelf_px);
    return k < compartments && in >= shelf_px;
  }
  static bool board(int u, int v) {
    const int v1 = v0 + compartments * (compartment_px + shelf_px) + shelf_px;
    return u >= u_side && v >= v0 && v < v1 && !back(u, v);
  }
};

BookcaseScene bookcaseScene(const PinholeIntrinsics& K, double units_per_m) {
  const DepthNoiseModel noise(K);
  BookcaseScene b;
  b.depth.create(K.height, K.width, CV_16UC1);
  b.colour.create(K.height, K.width, CV_8UC3);
  std::mt19937 rng(11);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const bool back = BookcaseScene::back(u, v), board = BookcaseScene::board(u, v);
      const double z = back ? 3.38 : board ? 3.10 : 3.40;
      b.depth.at<uint16_t>(v, u) = uint16_t(std::lround((z + noise.sigmaZ(z) * unit(rng)) * units_per_m));
      b.colour.at<cv::Vec3b>(v, u) = back ? cv::Vec3b(40, 70, 100) : board ? cv::Vec3b(120, 170, 210) : cv::Vec3b(200, 200, 200);
    }
  return b;
}

TEST(PlaneSegmenter, IsolatedStepSplitTakesABookcaseBackOutOfItsWall) {
  const PinholeIntrinsics K;
  const BookcaseScene scene = bookcaseScene(K, sceneCalibration().depth_units_per_m);
  const OrganizedCloud cloud = sceneCloud(scene.depth);
  // Of the back's pixels: the share in the wall's segment (the largest), and
  // the share in the segment holding most of them, with that segment.
  struct BackShares {
    double in_wall = 0, in_best = 0;
    int best = -1, back_px = 0;
  };
  auto shares = [&](const PlaneSegmentation& out) {
    std::map<int, int> on;
    int back_px = 0, wall = 0;
    for (size_t s = 0; s < out.segments.size(); ++s)
      if (out.segments[s].pixel_count > out.segments[size_t(wall)].pixel_count) wall = int(s);
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u)
        if (BookcaseScene::back(u, v)) {
          ++back_px;
          if (out.labels.at<int32_t>(v, u) >= 0) ++on[out.labels.at<int32_t>(v, u)];
        }
    BackShares b;
    b.back_px = back_px;
    b.in_wall = double(on[wall]) / back_px;
    for (const auto& [l, n] : on)
      if (l != wall && n > b.in_best * back_px) b.in_best = double(n) / back_px, b.best = l;
    return b;
  };
  PlaneSegmentation out;
  PlaneSegmenter(K).run(cloud, scene.colour, &out);
  ASSERT_FALSE(out.segments.empty());
  const BackShares with = shares(out);
  EXPECT_LT(with.in_wall, 0.1);
  ASSERT_GE(with.best, 0);
  // Two of the three compartments are one segment (the third, next to the
  // top shelf, joins the boards' segment before the step split), on the
  // back's plane and nothing else.
  EXPECT_GT(with.in_best, 0.6);
  const PlaneSegment& back = out.segments[size_t(with.best)];
  EXPECT_GT(with.in_best * with.back_px, 0.95 * back.pixel_count);
  EXPECT_NEAR(-back.rho_m, 3.38, 0.005);
  EXPECT_LT(std::acos(std::min(-back.n_camera.z(), 1.0)) * 180 / M_PI, 1.0);
  // Without it the back's compartments stay in the wall.
  PlaneSegmenterOptions o;
  o.step_isolated = false;
  PlaneSegmenter(K, o).run(cloud, scene.colour, &out);
  EXPECT_GT(shares(out).in_wall, 0.6);
}

TEST(PlaneSegmenter, DegenerateInputsGiveEmptyOrSensibleResults) {
  const PinholeIntrinsics K;
  const RgbdCalibration calib = sceneCalibration();
  const BackProjector bp(calib);
  PlaneSegmenter seg(K);
  OrganizedCloud cloud;
  PlaneSegmentation out;
  // All depth invalid.
  bp.run(cv::Mat::zeros(K.height, K.width, CV_16UC1), &cloud);
  seg.run(cloud, &out);
  EXPECT_TRUE(out.segments.empty());
  EXPECT_EQ(cv::countNonZero(out.labels >= 0), 0);
  // A flat wall 2 m away filling the image: one segment, nearly all pixels.
  bp.run(cv::Mat(K.height, K.width, CV_16UC1, cv::Scalar(10000)), &cloud);
  seg.run(cloud, &out);
  ASSERT_EQ(out.segments.size(), 1u);
  EXPECT_GT(out.segments[0].pixel_count, K.width * K.height * 95 / 100);
  EXPECT_NEAR(out.segments[0].n_camera.z(), -1.0, 1e-6);
  EXPECT_NEAR(out.segments[0].rho_m, -2.0, 1e-6);
  EXPECT_TRUE(out.segments[0].cov_s1_s2_rho.allFinite());
  // NaNs scattered in the cloud are skipped.
  for (size_t i = 0; i < cloud.xyz_m.size(); i += 3 * 7)
    cloud.xyz_m[i] = cloud.xyz_m[i + 1] = cloud.xyz_m[i + 2] = NAN;
  seg.run(cloud, &out);
  ASSERT_EQ(out.segments.size(), 1u);
  EXPECT_NEAR(out.segments[0].rho_m, -2.0, 1e-6);
  // Tiny images: fewer pixels than one cell or than min_pixels.
  for (const cv::Size size : {cv::Size(8, 6), cv::Size(1, 1), cv::Size(20, 20)}) {
    PinholeIntrinsics k = K.scaled(size.width, size.height);
    RgbdCalibration c = calib;
    c.depth = c.color = k;
    const BackProjector bp_small(c);
    PlaneSegmenter small(k);
    bp_small.run(cv::Mat(size, CV_16UC1, cv::Scalar(10000)), &cloud);
    small.run(cloud, &out);
    EXPECT_TRUE(out.segments.empty());
    EXPECT_EQ(out.labels.size(), size);
    // A cloud of another size than the camera's: re-sized, not a crash.
    bp.run(cv::Mat(K.height, K.width, CV_16UC1, cv::Scalar(10000)), &cloud);
    small.run(cloud, &out);
    EXPECT_EQ(out.segments.size(), 1u);
  }
  // Rows of a cell longer than the refinement's 16-pixel runs: cells of 24
  // px, and a last column / row of cells that also takes the pixels beyond
  // the grid (650 x 490). Every pixel of the wall is still labelled.
  for (const int cell : {16, 24}) {
    PinholeIntrinsics k = K.scaled(650, 490);
    RgbdCalibration c = calib;
    c.depth = c.color = k;
    PlaneSegmenterOptions o;
    o.cell_size_px = cell;
    PlaneSegmenter odd(k, o);
    BackProjector(c).run(cv::Mat(490, 650, CV_16UC1, cv::Scalar(10000)), &cloud);
    odd.run(cloud, &out);
    ASSERT_EQ(out.segments.size(), 1u) << "cell " << cell;
    EXPECT_EQ(out.segments[0].pixel_count, 650 * 490) << "cell " << cell;
    EXPECT_NEAR(out.segments[0].rho_m, -2.0, 1e-6);
  }
  // An empty cloud.
  OrganizedCloud empty;
  seg.run(empty, &out);
  EXPECT_TRUE(out.segments.empty());
  EXPECT_THROW(PlaneSegmenter(K,
                              [] {
                                PlaneSegmenterOptions o;
                                o.cell_size_px = 0;
                                return o;
                              }()),
               std::invalid_argument);
  EXPECT_THROW(PlaneSegmenter(K,
                              [] {
                                PlaneSegmenterOptions o;
                                o.step_smooth_se_m = -1;
                                return o;
                              }()),
               std::invalid_argument);
}

}  // namespace
