// Facet Studio: the model and the frame images without GL (StudioModel.*,
// FrameImages.*), the whole UI rendered headless through EGL and checked as a
// screenshot (StudioGl.*), and the real facet-studio binary: exit codes
// (StudioBinary.ExitCodes*) and one windowed run under xvfb-run
// (StudioBinary.WindowUnderXvfb*). GL tests skip with the reason when EGL,
// the shared data or xvfb-run are missing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "render/gl_context.h"
#include "render/scene_renderer.h"
#include "studio_test_support.h"
#include "test_support.h"
#include "ui/frame_images.h"
#include "ui/studio_app.h"
#include "ui/studio_model.h"

namespace facet::ui {
namespace {

namespace fs = std::filesystem;
using facet::test::TempDir;
using facet::test::quoted;
using facet::test::readAll;
using facet::test::runShell;
using facet::test::saveForInspection;

// [SECTION] a synthetic 7-Scenes recording: a fronto-parallel wall whose
// depth grows 0.1 m per frame, a colour gradient, and a pose per frame.
constexpr int kW = 160, kH = 120;

void writeSevenScenes(const fs::path& dir, int frames) {
  fs::create_directories(dir);
  facet::test::writeText(dir / "camera-intrinsics.txt", "150 0 79.5\n0 150 59.5\n0 0 1\n");
  for (int i = 0; i < frames; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "frame-%06d", i);
    cv::Mat depth_mm(kH, kW, CV_16UC1, cv::Scalar(1000 + 100 * i));
    depth_mm(cv::Rect(0, 0, 20, 20)).setTo(0);  // a hole: no reading
    cv::Mat color(kH, kW, CV_8UC3);
    for (int v = 0; v < kH; ++v)
      for (int u = 0; u < kW; ++u) color.at<cv::Vec3b>(v, u) = cv::Vec3b(uint8_t(u), uint8_t(2 * v), 200);
    ASSERT_TRUE(cv::imwrite((dir / (std::string(stem) + ".depth.png")).string(), depth_mm));
    ASSERT_TRUE(cv::imwrite((dir / (std::string(stem) + ".color.png")).string(), color));
    std::ostringstream pose;
    pose << "1 0 0 " << 0.1 * i << "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
    facet::test::writeText(dir / (std::string(stem) + ".pose.txt"), pose.str());
  }
}

class StudioModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    writeSevenScenes(tmp_ / "rec", 3);
    ASSERT_TRUE(model_.openRecording(tmp_ / "rec")) << model_.openError();
  }
  TempDir tmp_;
  StudioModel model_;
};

// [SECTION] model, no GL

TEST(StudioModel, StartsEmptyAndIgnoresFrameCommands) {
  StudioModel m;
  EXPECT_FALSE(m.hasRecording());
  m.setFrame(3);
  m.step(1);
  m.togglePlay();
  EXPECT_FALSE(m.playing());
  EXPECT_EQ(m.frame(), nullptr);
  EXPECT_TRUE(m.geometry().points.empty());
}

TEST_F(StudioModelTest, OpensOnTheFirstFrameWithItsGeometry) {
  EXPECT_EQ(model_.frameCount(), 3u);
  EXPECT_EQ(model_.frameIndex(), 0u);
  ASSERT_NE(model_.frame(), nullptr);
  EXPECT_EQ(model_.frame()->info.name, "frame-000000");
  EXPECT_EQ(model_.cloud().valid_count, kW * kH - 20 * 20);
  EXPECT_EQ(model_.viewStride(), 1);  // 18,800 points are under the limit
  EXPECT_EQ(model_.geometry().points.size(), size_t(kW * kH - 20 * 20));
  EXPECT_EQ(model_.geometry().lines.size(), 2u * (8 + 3));  // frustum + axes segments
  EXPECT_TRUE(model_.openError().empty());
  EXPECT_NEAR(model_.playbackFps(), 30.0, 1e-6);  // 7-Scenes stamps are index / 30
}

TEST(StudioModel, StrideKeepsTheViewUnderThePointLimit) {
  TempDir tmp;
  writeSevenScenes(tmp / "rec", 1);
  StudioModelOptions o;
  o.max_view_points = 2000;
  StudioModel m(o);
  ASSERT_TRUE(m.openRecording(tmp / "rec"));
  EXPECT_EQ(m.viewStride(), 4);  // ceil(sqrt(18800 / 2000))
  EXPECT_LE(m.geometry().points.size(), 2000u);
  EXPECT_GT(m.geometry().points.size(), 500u);
}

TEST_F(StudioModelTest, SetFrameClampsToTheRecording) {
  const uint64_t v0 = model_.frameVersion();
  model_.setFrame(2);
  EXPECT_EQ(model_.frameIndex(), 2u);
  EXPECT_EQ(model_.frame()->info.name, "frame-000002");
  EXPECT_NE(model_.frameVersion(), v0);
  // Frame 2's wall is at 1.2 m.
  EXPECT_NEAR(model_.cloud().at(80, 60)[2], 1.2f, 1e-4f);
  model_.setFrame(99);
  EXPECT_EQ(model_.frameIndex(), 2u);
  model_.setFrame(-5);
  EXPECT_EQ(model_.frameIndex(), 0u);
  const uint64_t v1 = model_.frameVersion();
  model_.setFrame(0);  // already shown: nothing reloads
  EXPECT_EQ(model_.frameVersion(), v1);
}

TEST_F(StudioModelTest, StepClampsAtBothEnds) {
  model_.step(-1);
  EXPECT_EQ(model_.frameIndex(), 0u);
  model_.step(+1);
  model_.step(+1);
  EXPECT_EQ(model_.frameIndex(), 2u);
  model_.step(+1);
  EXPECT_EQ(model_.frameIndex(), 2u);
  model_.step(-5);
  EXPECT_EQ(model_.frameIndex(), 0u);
}

TEST_F(StudioModelTest, PlaybackWrapsAroundAndMovesOneFramePerTick) {
  model_.setFrame(1);
  model_.togglePlay();
  ASSERT_TRUE(model_.playing());
  model_.tick(0.001);  // less than one period (1/30 s)
  EXPECT_EQ(model_.frameIndex(), 1u);
  model_.tick(0.040);
  EXPECT_EQ(model_.frameIndex(), 2u);
  model_.tick(1.0);                    // a long stall still advances one frame only
  EXPECT_EQ(model_.frameIndex(), 0u);  // wrapped past the last frame
  model_.togglePlay();
  model_.tick(1.0);
  EXPECT_EQ(model_.frameIndex(), 0u);
}

TEST_F(StudioModelTest, BadPathSetsTheErrorAndKeepsThePreviousRecording) {
  model_.setFrame(1);
  const Recording* before = model_.recording();
  EXPECT_FALSE(model_.openRecording(tmp_ / "no-such-folder"));
  EXPECT_NE(model_.openError().find("no-such-folder"), std::string::npos) << model_.openError();
  EXPECT_NE(model_.openError().find("does not exist"), std::string::npos) << model_.openError();
  EXPECT_EQ(model_.recording(), before);
  EXPECT_EQ(model_.frameIndex(), 1u);
  ASSERT_NE(model_.frame(), nullptr);
  EXPECT_EQ(model_.requestedPath(), tmp_ / "no-such-folder");  // the panel keeps what was typed
  // An empty folder is an error too; a good open clears the message.
  fs::create_directories(tmp_ / "empty");
  EXPECT_FALSE(model_.openRecording(tmp_ / "empty"));
  EXPECT_NE(model_.openError().find("empty"), std::string::npos);
  EXPECT_TRUE(model_.openRecording(tmp_ / "rec"));
  EXPECT_TRUE(model_.openError().empty());
  EXPECT_EQ(model_.frameIndex(), 0u);
}

TEST_F(StudioModelTest, AnUnreadableFrameIsReportedNotThrown) {
  fs::remove(tmp_ / "rec" / "frame-000002.depth.png");
  model_.setFrame(2);
  EXPECT_EQ(model_.frameIndex(), 2u);
  EXPECT_EQ(model_.frame(), nullptr);
  EXPECT_NE(model_.frameError().find("frame-000002.depth.png"), std::string::npos) << model_.frameError();
  EXPECT_TRUE(model_.geometry().points.empty());
  model_.step(-1);
  EXPECT_TRUE(model_.frameError().empty());
  EXPECT_NE(model_.frame(), nullptr);
}

TEST(FrameImages, ColorizeDepthIsBlackWithoutAReadingAndTurboWithin) {
  RgbdCalibration calib;
  calib.depth_units_per_m = 1000;
  cv::Mat depth(2, 3, CV_16UC1);
  depth.at<uint16_t>(0, 0) = 0;      // no reading
  depth.at<uint16_t>(0, 1) = 65535;  // 7-Scenes' hole marker
  depth.at<uint16_t>(0, 2) = 500;    // near end
  depth.at<uint16_t>(1, 0) = 5000;   // far end
  depth.at<uint16_t>(1, 1) = 9000;   // beyond: saturates
  depth.at<uint16_t>(1, 2) = 2750;   // middle
  const cv::Mat bgr = colorizeDepth(depth, calib);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(bgr.at<cv::Vec3b>(1, 0), bgr.at<cv::Vec3b>(1, 1));
  EXPECT_GT(bgr.at<cv::Vec3b>(0, 2)[0], bgr.at<cv::Vec3b>(0, 2)[2]);  // near: blue
  EXPECT_GT(bgr.at<cv::Vec3b>(1, 0)[2], bgr.at<cv::Vec3b>(1, 0)[0]);  // far: red
  EXPECT_GT(bgr.at<cv::Vec3b>(1, 2)[1], 150);                         // middle: green
  EXPECT_NEAR(depthAtPixel_m(depth, calib, 2, 1), 2.75f, 1e-6f);
  EXPECT_TRUE(std::isnan(depthAtPixel_m(depth, calib, 0, 0)));
  EXPECT_TRUE(std::isnan(depthAtPixel_m(depth, calib, 7, 0)));
}

// [SECTION] the whole UI through EGL

fs::path dataDir() { return facet::test::dataDir(); }

#define SKIP_WITHOUT_DATA(dir) FACET_SKIP_WITHOUT_DATA(dir)

// Fraction of the region's pixels that differ clearly from `bg`.
double fractionNotBackground(const cv::Mat& bgr, const cv::Rect& region, const cv::Vec3b& bg) {
  const cv::Mat roi = bgr(region & cv::Rect(0, 0, bgr.cols, bgr.rows));
  size_t differ = 0;
  for (int v = 0; v < roi.rows; ++v)
    for (int u = 0; u < roi.cols; ++u) {
      const cv::Vec3b p = roi.at<cv::Vec3b>(v, u);
      if (std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 30) ++differ;
    }
  return roi.total() ? double(differ) / double(roi.total()) : 0;
}

cv::Vec3b sceneBackgroundBgr() {
  const Eigen::Vector3f rgb = render::DrawStyle().background_rgb * 255.f;
  return cv::Vec3b(uint8_t(std::lround(rgb.z())), uint8_t(std::lround(rgb.y())),
                   uint8_t(std::lround(rgb.x())));
}

void expectStudioScreenshot(const fs::path& recording, const RecordingOptions& rec_options,
                            const std::string& name) {
  StudioModel model;
  ASSERT_TRUE(model.openRecording(recording, rec_options)) << model.openError();
  model.setFrame(10);
  TempDir tmp;
  StudioOptions o;
  o.backend = "egl";
  o.frames = 4;  // ImGui sizes tables and auto-fit content over the first frames
  o.screenshot = tmp / "studio.png";
  RUN_HEADLESS_OR_SKIP(r, model, o);
  EXPECT_EQ(r.frames_rendered, 4);
  EXPECT_EQ(r.scenes_drawn, 1u) << "an unchanged 3-D view must not be redrawn";
  const cv::Mat shot = cv::imread(o.screenshot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(shot.empty()) << "no screenshot at " << o.screenshot;
  saveForInspection(shot, name);
  EXPECT_EQ(shot.cols, 1280);
  EXPECT_EQ(shot.rows, 800);
  cv::Scalar mean, stddev;
  cv::meanStdDev(shot, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << "the screenshot looks blank";
  // The 3-D view: large (the biggest panel) and mostly drawn cloud.
  const cv::Rect view = r.viewport_rect_px;
  EXPECT_GT(view.area(), 1280 * 800 / 3) << "3-D view " << view;
  const double drawn = fractionNotBackground(shot, view, sceneBackgroundBgr());
  EXPECT_GT(drawn, 0.12) << "3-D view " << view << " shows only " << drawn * 100 << " % non-background";
  // The file and the in-memory frame are the same image.
  EXPECT_EQ(cv::norm(shot, r.last_frame_bgr, cv::NORM_INF), 0.0);
}

TEST(StudioGl, SevenScenesScreenshotShowsTheCloud) {
  const fs::path dir = facet::test::kitchenDir();
  SKIP_WITHOUT_DATA(dir);
  expectStudioScreenshot(dir, facet::test::kitchenOptions(), "studio-7scenes.png");
}

TEST(StudioGl, IclScreenshotShowsTheCloud) {
  const fs::path dir = dataDir() / "icl-nuim-livingroom1";
  SKIP_WITHOUT_DATA(dir);
  expectStudioScreenshot(dir, {}, "studio-icl.png");
}

TEST(StudioGl, BadRecordingIsShownInRedInTheRecordingPanel) {
  StudioModel model;
  EXPECT_FALSE(model.openRecording("/no/such/recording"));
  StudioOptions o;
  o.backend = "egl";
  o.frames = 3;
  o.width_px = 1024, o.height_px = 640;
  o.capture_last_frame = true;
  RUN_HEADLESS_OR_SKIP(r, model, o);
  const cv::Mat& shot = r.last_frame_bgr;
  ASSERT_EQ(shot.size(), cv::Size(1024, 640));
  saveForInspection(shot, "studio-bad-recording.png");
  // The recording panel is the left column; the error text is red there.
  const cv::Mat left = shot(cv::Rect(0, 0, r.viewport_rect_px.x, shot.rows));
  int red = 0;
  for (int v = 0; v < left.rows; ++v)
    for (int u = 0; u < left.cols; ++u) {
      const cv::Vec3b p = left.at<cv::Vec3b>(v, u);
      if (p[2] > 180 && p[1] < 130 && p[0] < 130) ++red;
    }
  EXPECT_GT(red, 200) << "no red error text in the recording panel";
  EXPECT_LT(fractionNotBackground(shot, r.viewport_rect_px, sceneBackgroundBgr()), 0.05);
}

TEST(StudioGl, OptionsAreChecked) {
  StudioModel model;
  StudioOptions o;
  o.backend = "egl";
  EXPECT_THROW(runStudio(model, o), std::invalid_argument);  // egl needs --frames
  o.frames = 1;
  o.width_px = 10;
  EXPECT_THROW(runStudio(model, o), std::invalid_argument);
  o.width_px = 1280;
  o.backend = "vulkan";
  EXPECT_THROW(runStudio(model, o), std::invalid_argument);
}

// [SECTION] the real binary


const fs::path kStudio = FACET_STUDIO_EXE;

TEST(StudioBinary, ExitCodesAndABadRecordingStillGivesAScreenshot) {
  ASSERT_TRUE(fs::exists(kStudio)) << kStudio;
  TempDir tmp;
  const std::string exe = quoted(kStudio);
  const std::string log = " 2>" + quoted(tmp / "err.txt");
  EXPECT_EQ(runShell(exe + " --help >/dev/null" + log), 0);
  EXPECT_EQ(runShell(exe + " --size 12 --backend egl --frames 1" + log), 2);
  EXPECT_EQ(runShell(exe + " --backend nope" + log), 2);
  EXPECT_EQ(runShell(exe + " --backend egl" + log), 2) << "egl without --frames";
  const fs::path png = tmp / "bad.png";
  const int code =
      runShell(exe + " /no/such/recording --backend egl --frames 3 --screenshot " + quoted(png) + log);
  if (code == 4) GTEST_SKIP() << "EGL unavailable: " << readAll(tmp / "err.txt");
  EXPECT_EQ(code, 0) << readAll(tmp / "err.txt");
  EXPECT_NE(readAll(tmp / "err.txt").find("/no/such/recording"), std::string::npos)
      << readAll(tmp / "err.txt");
  EXPECT_FALSE(cv::imread(png.string()).empty());
}

TEST(StudioBinary, WindowUnderXvfb) {
  if (runShell("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed";
  const fs::path dir = dataDir() / "icl-nuim-livingroom1";
  SKIP_WITHOUT_DATA(dir);
  TempDir tmp;
  const fs::path png = tmp / "window.png";
  const int code = runShell("xvfb-run -a -s '-screen 0 1280x800x24' " + quoted(kStudio) + " " + quoted(dir) +
                            " --backend window --no-layout --frames 10 --frame 50 --screenshot " + quoted(png) +
                            " >/dev/null 2>" + quoted(tmp / "err.txt"));
  ASSERT_EQ(code, 0) << readAll(tmp / "err.txt");
  const cv::Mat shot = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(shot.empty()) << "no screenshot; stderr: " << readAll(tmp / "err.txt");
  saveForInspection(shot, "studio-window.png");
  EXPECT_EQ(shot.size(), cv::Size(1280, 800));
  cv::Scalar mean, stddev;
  cv::meanStdDev(shot, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << "the window screenshot looks blank";
}

}  // namespace
}  // namespace facet::ui
