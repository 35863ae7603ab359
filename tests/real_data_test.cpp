// The recordings of the shared real-data folder (FACET_DATA_DIR, see
// ../shared/data/README.md) open as their README describes. Each test skips
// with a message when its folder is absent (a fresh clone has no ../shared).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>

#include "core/image_io.h"
#include "core/point_cloud.h"
#include "core/recording.h"
#include "core/recording_stats.h"
#include "core/text_formats.h"
#include "test_support.h"

namespace facet {
namespace {

namespace fs = std::filesystem;

// Returns the folder, or an empty path after GTEST_SKIP()-ing the caller's test
// (the caller must return when the path is empty).
fs::path dataPath(const std::string& rel) {
  const fs::path p = test::dataDir() / rel;
  std::error_code ec;
  if (!fs::exists(p, ec)) return {};
  return p;
}

#define REQUIRE_DATA(var, rel)                                                                  \
  const fs::path var = dataPath(rel);                                                           \
  if (var.empty()) {                                                                            \
    GTEST_SKIP() << "real data not found: " << (test::dataDir() / (rel)).string()               \
                 << " (set FACET_DATA_DIR to the shared data folder, see ../shared/data/README.md)"; \
  }

constexpr const char* kRedkitchen = "7scenes-redkitchen-seq01";

class SevenScenesRedkitchen : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path dir = dataPath(kRedkitchen);
    if (dir.empty()) return;
    try {
      rec_ = openRecording(dir).release();
    } catch (const std::exception& e) {
      open_error_ = e.what();  // reported as a failure by each test, not a skip
    }
  }
  static void TearDownTestSuite() {
    delete rec_;
    rec_ = nullptr;
  }
  void SetUp() override {
    if (!open_error_.empty()) FAIL() << "opening the recording failed: " << open_error_;
    if (!rec_)
      GTEST_SKIP() << "real data not found: " << (test::dataDir() / kRedkitchen).string()
                   << " (set FACET_DATA_DIR to the shared data folder)";
  }
  static Recording* rec_;
  static std::string open_error_;
};
Recording* SevenScenesRedkitchen::rec_ = nullptr;
std::string SevenScenesRedkitchen::open_error_;

TEST_F(SevenScenesRedkitchen, FormatFramesAndIntrinsics) {
  EXPECT_EQ(detectFormat(rec_->root()), "7scenes");
  EXPECT_EQ(rec_->format(), "7scenes");
  ASSERT_EQ(rec_->size(), 1000u);
  EXPECT_EQ(rec_->info(0).name, "frame-000000");
  EXPECT_EQ(rec_->info(999).name, "frame-000999");
  const PinholeIntrinsics& k = rec_->calibration().depth;
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_DOUBLE_EQ(k.fx, 585);
  EXPECT_DOUBLE_EQ(k.fy, 585);
  EXPECT_DOUBLE_EQ(k.cx, 320);
  EXPECT_DOUBLE_EQ(k.cy, 240);
  EXPECT_DOUBLE_EQ(rec_->calibration().depth_units_per_m, 1000);
  EXPECT_TRUE(rec_->calibration().registered());  // until a calibration file says otherwise
}

TEST_F(SevenScenesRedkitchen, AllPosesAreRigid) {
  ASSERT_EQ(rec_->groundTruthCount(), 1000u);
  double worst = 0;
  for (const FrameInfo& f : rec_->frames()) {
    ASSERT_TRUE(f.T_world_camera) << f.name;
    const Eigen::Matrix3d R = f.T_world_camera->linear();
    worst = std::max(worst, (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
    ASSERT_NEAR(R.determinant(), 1.0, 1e-9) << f.name;
    ASSERT_TRUE(f.T_world_camera->translation().allFinite()) << f.name;
  }
  EXPECT_LT(worst, 1e-9);
  // Identical orientation reads as zero angle (the raw files read 1-2 degrees).
  const Eigen::Matrix3d R0 = rec_->info(0).T_world_camera->linear();
  const double c = std::clamp(((R0.transpose() * R0).trace() - 1) / 2, -1.0, 1.0);
  EXPECT_LT(std::acos(c), 1e-6);
  // One hand-held take: consecutive frames are close together.
  for (size_t i = 1; i < rec_->size(); ++i)
    ASSERT_LT((rec_->info(i).T_world_camera->translation() - rec_->info(i - 1).T_world_camera->translation()).norm(),
              0.1)
        << "frame " << i;
}

TEST_F(SevenScenesRedkitchen, DepthRangeOverTheTake) {
  const auto t0 = std::chrono::steady_clock::now();
  const DepthStats s = scanDepthStats(*rec_, 1, 2);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(s.frames_scanned, 1000u);
  // README: "valid 801-3975 mm over the take", 65535 is a hole, not 65.5 m.
  EXPECT_EQ(s.min_raw, 801);
  EXPECT_EQ(s.max_raw, 3975);
  EXPECT_NEAR(s.median_m, 1.8, 0.15);
  EXPECT_NEAR(s.valid_fraction, 0.89, 0.03);
  RecordProperty("scan_seconds", std::to_string(secs));
}

TEST_F(SevenScenesRedkitchen, HolesMarked65535AreInvalid) {
  // Find a frame with 65535 readings (59 frames have them).
  for (size_t i = 0; i < rec_->size(); i += 1) {
    const cv::Mat d = loadDepthImage(rec_->info(i).depth_path);
    const int holes = cv::countNonZero(d == 65535);
    if (holes == 0) continue;
    const int zeros = cv::countNonZero(d == 0);
    OrganizedCloud cloud;
    BackProjector(rec_->calibration()).run(d, &cloud);
    EXPECT_EQ(cloud.valid_count, int(d.total()) - holes - zeros) << rec_->info(i).name;
    cv::Point at;
    cv::minMaxLoc(d, nullptr, nullptr, nullptr, &at);
    EXPECT_TRUE(std::isnan(cloud.at(at.x, at.y)[2]));
    for (size_t k = 0; k < cloud.xyz_m.size(); k += 3)
      if (cloud.xyz_m[k + 2] == cloud.xyz_m[k + 2]) {
        ASSERT_LT(cloud.xyz_m[k + 2], 4.0f);
      }
    return;
  }
  FAIL() << "no frame of the take has 65535 readings (the README says 59 do)";
}

TEST_F(SevenScenesRedkitchen, CalibrationFileRegistersColour) {
  const fs::path calib = test::sourceDir() / "assets" / "calibration" / "7scenes-kinect.json";
  ASSERT_TRUE(fs::exists(calib)) << calib;
  RecordingOptions o;
  o.calibration_file = calib;
  const auto rec = openRecording(rec_->root(), o);
  const RgbdCalibration& c = rec->calibration();
  EXPECT_FALSE(c.registered());
  EXPECT_DOUBLE_EQ(c.color.fx, 532.57);
  EXPECT_DOUBLE_EQ(c.color.fy, 531.54);
  EXPECT_DOUBLE_EQ(c.depth.fx, 598.84);
  EXPECT_DOUBLE_EQ(c.depth.fy, 587.62);
  EXPECT_TRUE(c.T_color_depth.translation().isApprox(Eigen::Vector3d(0.0234, 0.0062, 0.0105)));
  const Frame f = rec->load(0);
  ASSERT_EQ(f.color_bgr.size(), cv::Size(640, 480));
  ASSERT_EQ(f.color_registered.size(), f.depth_raw.size());
  EXPECT_NE(f.color_registered.data, f.color_bgr.data);
  const double mean_diff = cv::norm(f.color_registered, f.color_bgr, cv::NORM_L1) / double(f.color_bgr.total() * 3);
  EXPECT_GT(mean_diff, 1.0);
  // Registered colour is black exactly where depth is missing.
  cv::Mat grey;
  cv::Mat registered_any = f.color_registered.reshape(1, int(f.color_registered.total()));
  cv::reduce(registered_any, grey, 1, cv::REDUCE_MAX);
  grey = grey.reshape(1, f.depth_raw.rows);
  const cv::Mat no_depth = (f.depth_raw == 0) | (f.depth_raw == 65535);
  EXPECT_EQ(cv::countNonZero(grey & no_depth), 0);
}

TEST(IclNuimLivingroom1, FormatFramesAndIntrinsics) {
  REQUIRE_DATA(dir, "icl-nuim-livingroom1");
  EXPECT_EQ(detectFormat(dir), "icl");
  const auto rec = openRecording(dir);
  EXPECT_EQ(rec->format(), "icl");
  EXPECT_EQ(rec->size(), 211u);
  EXPECT_FALSE(rec->hasGroundTruth());
  const PinholeIntrinsics& k = rec->calibration().depth;
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_DOUBLE_EQ(k.fx, 525);
  EXPECT_DOUBLE_EQ(k.fy, 525);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  const Frame f = rec->load(210);
  EXPECT_EQ(f.depth_raw.type(), CV_16UC1);
  EXPECT_EQ(f.color_bgr.size(), cv::Size(640, 480));
  EXPECT_EQ(f.color_registered.data, f.color_bgr.data);
}

TEST(IclNoisy5, TrajectoryLogPoses) {
  REQUIRE_DATA(dir, "formats/icl-noisy-5");
  const auto rec = openRecording(dir);
  EXPECT_EQ(rec->format(), "icl");
  ASSERT_EQ(rec->size(), 5u);
  EXPECT_EQ(rec->groundTruthCount(), 5u);
  const auto log = readRedwoodLog(dir / "trajectory.log");
  ASSERT_EQ(log.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(rec->info(size_t(i)).T_world_camera);
    EXPECT_TRUE(rec->info(size_t(i)).T_world_camera->isApprox(log.at(i), 1e-12));
    const Eigen::Matrix3d R = log.at(i).linear();
    EXPECT_TRUE((R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-9));
  }
  // First pose of the file: translation (-0.3106, 0.5730, 2.1265).
  EXPECT_TRUE(log.at(0).translation().isApprox(Eigen::Vector3d(-0.31057997, 0.57301224, 2.12648002), 1e-6));
  EXPECT_EQ(rec->info(3).color_path, dir / "color/00003.jpg");
  EXPECT_NO_THROW(rec->load(4));
}

TEST(FormatsTumFrame, OpensAsTumFrameInMetresOver5000) {
  REQUIRE_DATA(file, "formats/TUM_depth.png");
  EXPECT_EQ(detectFormat(file), "pair");
  const auto rec = openRecording(file);
  EXPECT_EQ(rec->format(), "tum-frame");
  ASSERT_EQ(rec->size(), 1u);
  EXPECT_DOUBLE_EQ(rec->calibration().depth_units_per_m, 5000);
  EXPECT_EQ(rec->info(0).color_path.filename(), "TUM_color.png");
  const Frame f = rec->load(0);
  ASSERT_EQ(f.depth_raw.size(), cv::Size(640, 480));
  EXPECT_EQ(f.color_bgr.size(), cv::Size(640, 480));
  const DepthStats s = scanDepthStats(*rec);
  // Measured: median 2.415 m, valid 1.464-9.331 m, 81 % valid. Read as
  // millimetres the median would be 12 m, not a room.
  EXPECT_GT(s.median_m, 1.5);
  EXPECT_LT(s.median_m, 4.0);
  EXPECT_GT(s.min_m, 0.4);  // a Kinect sees nothing nearer
  EXPECT_LT(s.max_m, 10.0);
  EXPECT_GT(s.valid_fraction, 0.5);
}

TEST(RealData, OtherFormatsFolderFilesDecode) {
  REQUIRE_DATA(dir, "formats");
  // The 16-bit PGM of NYU and the SUN PNG decode as depth images.
  for (const char* name : {"NYU_depth.pgm", "SUN_depth.png"}) {
    if (!fs::exists(dir / name)) continue;
    const cv::Mat d = loadDepthImage(dir / name);
    EXPECT_EQ(d.type(), CV_16UC1) << name;
    EXPECT_GT(cv::countNonZero(d), 0) << name;
    EXPECT_EQ(readImageSize(dir / name), d.size()) << name;
  }
  for (const char* name : {"NYU_color.ppm", "SUN_color.jpg", "TUM_color.png"}) {
    if (!fs::exists(dir / name)) continue;
    EXPECT_EQ(loadColorImage(dir / name).type(), CV_8UC3) << name;
  }
}

}  // namespace
}  // namespace facet
