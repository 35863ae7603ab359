// Rendering through EGL: a fixed scene compared against a golden PNG, and the
// backend selection. Skips (with the reason) where EGL cannot start.
//
// Golden comparison tolerances (8-bit channels):
//   mean |diff| <= 0.5  catches a shifted view, a wrong colour or a lost
//                       primitive (each moves the mean by several units);
//   <= 0.5 % of pixels may differ by more than 40: llvmpipe rasterises
//                       points and lines exactly on one machine, but other
//                       Mesa builds may move an edge pixel.
// On failure the actual and diff images are written to FACET_GLTEST_OUT.
// Regenerate the golden with FACET_UPDATE_GOLDEN=1 after an intended change,
// and look at it before committing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/gl_context.h"
#include "render/snapshot.h"

namespace fs = std::filesystem;
using namespace facet;

namespace {

std::unique_ptr<render::GlContext> eglOrSkip() {
  try {
    return render::createGlContext("egl");
  } catch (const render::RenderUnavailable& e) {
    return nullptr;
  }
}

// A room corner seen by a 160x120 camera: floor (y = 1.2 m), back wall
// (z = 3 m) and left wall (x = -1.5 m), each with its own colour pattern.
render::SceneGeometry cornerScene() {
  PinholeIntrinsics K;
  K.width = 160, K.height = 120, K.fx = K.fy = 130, K.cx = 79.5, K.cy = 59.5;
  OrganizedCloud cloud;
  cloud.width = K.width, cloud.height = K.height;
  cloud.xyz_m.resize(size_t(K.width) * K.height * 3);
  cv::Mat color(K.height, K.width, CV_8UC3);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const double rx = (u - K.cx) / K.fx, ry = (v - K.cy) / K.fy;
      double z = 3.0;  // back wall
      cv::Vec3b bgr(200, 140, 60);
      if (rx < 0 && -1.5 / rx < z) z = -1.5 / rx, bgr = cv::Vec3b(60, 60, 210);  // left wall
      if (ry > 0 && 1.2 / ry < z) z = 1.2 / ry, bgr = cv::Vec3b(90, 190, 90);     // floor
      if (((u / 10) + (v / 10)) % 2) bgr *= 0.7;
      float* p = &cloud.xyz_m[3 * (size_t(v) * K.width + u)];
      p[0] = float(rx * z), p[1] = float(ry * z), p[2] = float(z);
      color.at<cv::Vec3b>(v, u) = bgr;
    }
  cloud.valid_count = K.width * K.height;
  render::SceneGeometry g;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  render::appendCloud(cloud, color, I, 1, &g);
  render::appendFrustum(K, I, 0.5f, cv::Vec3b(255, 200, 40), &g);
  render::appendAxes(I, 0.3f, &g);
  return g;
}

}  // namespace

TEST(RenderBackend, UnknownNameListsTheValidOnes) {
  try {
    render::createGlContext("vulkan");
    FAIL() << "an unknown backend must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("egl, window"), std::string::npos) << e.what();
  }
}

TEST(RenderGolden, CornerSceneMatchesGolden) {
  auto ctx = eglOrSkip();
  if (!ctx) GTEST_SKIP() << "EGL is not available here (no Mesa surfaceless platform)";
  const render::SceneGeometry g = cornerScene();
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const render::OrbitView view = render::defaultFrameView(g, I, 35.f, 25.f, 1.f);
  render::DrawStyle style;
  style.point_size_px = 3.f;  // fixed: no MSAA, fixed point size and image size
  const cv::Mat actual = render::renderOffscreen(g, view.camera(), 320, 240, style);
  ASSERT_EQ(actual.cols, 320);
  ASSERT_EQ(actual.rows, 240);

  const fs::path golden_path = fs::path(FACET_GOLDEN_DIR) / "corner_scene.png";
  if (std::getenv("FACET_UPDATE_GOLDEN")) {
    ASSERT_TRUE(cv::imwrite(golden_path.string(), actual));
    GTEST_SKIP() << "golden written to " << golden_path << "; look at it before committing";
  }
  const cv::Mat golden = cv::imread(golden_path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(golden.empty()) << "missing golden " << golden_path;
  ASSERT_EQ(golden.size(), actual.size());

  cv::Mat diff;
  cv::absdiff(actual, golden, diff);
  const cv::Scalar mean = cv::mean(diff);
  const double mean_abs = (mean[0] + mean[1] + mean[2]) / 3.0;
  cv::Mat max_channel;
  cv::Mat channels[3];
  cv::split(diff, channels);
  cv::max(channels[0], channels[1], max_channel);
  cv::max(max_channel, channels[2], max_channel);
  const double big_fraction = double(cv::countNonZero(max_channel > 40)) / double(max_channel.total());
  const bool ok = mean_abs <= 0.5 && big_fraction <= 0.005;
  if (!ok) {
    fs::create_directories(FACET_GLTEST_OUT);
    cv::imwrite(std::string(FACET_GLTEST_OUT) + "/corner_scene.actual.png", actual);
    cv::imwrite(std::string(FACET_GLTEST_OUT) + "/corner_scene.diff.png", diff * 4);
  }
  EXPECT_LE(mean_abs, 0.5) << "see " << FACET_GLTEST_OUT;
  EXPECT_LE(big_fraction, 0.005) << "see " << FACET_GLTEST_OUT;
}

TEST(RenderGolden, PointsAppearWhereTheyAre) {
  // Independent of the golden: one white point straight ahead of the view
  // lands in the image centre, nothing else is drawn.
  auto ctx = eglOrSkip();
  if (!ctx) GTEST_SKIP() << "EGL is not available here (no Mesa surfaceless platform)";
  render::SceneGeometry g;
  g.points.push_back({0.f, 0.f, -2.f, 255, 255, 255, 255});
  render::ViewCamera cam;  // at the origin looking down -z
  render::DrawStyle style;
  style.point_size_px = 5.f;
  style.background_rgb = Eigen::Vector3f::Zero();
  const cv::Mat img = render::renderOffscreen(g, cam, 64, 48, style);
  const cv::Vec3b c = img.at<cv::Vec3b>(24, 32);
  EXPECT_EQ(c, cv::Vec3b(255, 255, 255));
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(grey), 25) << "a 5 px point covers 5x5 pixels";
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
}
