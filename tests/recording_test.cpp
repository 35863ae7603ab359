// Recordings (core/recording.h, core/recording_stats.h) built in temp folders
// from code, one per format, plus the ways a user's folder can be wrong.
#include "core/recording.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "core/point_cloud.h"
#include "core/recording_stats.h"
#include "test_support.h"

namespace facet {
namespace {

namespace fs = std::filesystem;
using test::TempDir;
using test::writeText;

constexpr int kW = 80, kH = 60;

void writePng(const fs::path& p, const cv::Mat& m) {
  fs::create_directories(p.parent_path());
  ASSERT_TRUE(cv::imwrite(p.string(), m)) << p;
}
cv::Mat solidColor(uint8_t b, int w = kW, int h = kH) { return cv::Mat(h, w, CV_8UC3, cv::Scalar(b, 128, 255 - b)); }
// Plane z = 1 m + 5 mm per column, in `units` per metre.
cv::Mat planeDepth(double units, int w = kW, int h = kH) {
  cv::Mat d(h, w, CV_16UC1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) d.at<uint16_t>(v, u) = uint16_t(std::lround((1.0 + 0.005 * u) * units));
  return d;
}
RecordingOptions withFormat(const char* format) {
  RecordingOptions o;
  o.format = format;
  return o;
}
std::string stamp(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", t);
  return buf;
}

// ------------------------------------------------------------------- TUM

constexpr double kT0 = 1305031102.0;

// Depth at t0 + 0.0, 0.1, 0.2, 0.3; colour 5 ms after, 15 ms before, 30 ms
// after (too far: that depth frame is skipped) and 10 ms after. Ground truth
// every 50 ms from t0 - 25 ms to t0 + 275 ms: x = 2 m/s * dt, yaw = 1 rad/s * dt.
fs::path makeTum(const TempDir& tmp) {
  const fs::path dir = tmp / "tum-seq";
  const double depth_dt[] = {0.0, 0.1, 0.2, 0.3};
  const double rgb_dt[] = {0.005, 0.085, 0.230, 0.310};
  std::string depth_txt = "# depth maps\n# timestamp filename\n", rgb_txt = "# color images\r\n";
  for (int i = 0; i < 4; ++i) {
    const std::string d = "depth/" + stamp(kT0 + depth_dt[i]) + ".png";
    const std::string c = "rgb/" + stamp(kT0 + rgb_dt[i]) + ".png";
    writePng(dir / d, planeDepth(5000));
    writePng(dir / c, solidColor(uint8_t(10 * (i + 1))));
    depth_txt += stamp(kT0 + depth_dt[i]) + " " + d + "\n";
    rgb_txt += stamp(kT0 + rgb_dt[i]) + " " + c + "\r\n";
  }
  writeText(dir / "depth.txt", depth_txt);
  writeText(dir / "rgb.txt", rgb_txt);
  std::string gt = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  for (int k = 0; k <= 6; ++k) {
    const double dt = -0.025 + 0.05 * k;
    char line[160];
    std::snprintf(line, sizeof line, "%.6f %.9f 0.5 1.5 0 0 %.12f %.12f\n", kT0 + dt, 2 * dt,
                  std::sin(dt / 2), std::cos(dt / 2));
    gt += line;
  }
  writeText(dir / "groundtruth.txt", gt);
  return dir;
}

TEST(TumRecording, PairsByTimestampAndInterpolatesGroundTruth) {
  TempDir tmp;
  const fs::path dir = makeTum(tmp);
  EXPECT_EQ(detectFormat(dir), "tum");
  const auto rec = openRecording(dir);
  EXPECT_EQ(rec->format(), "tum");
  ASSERT_EQ(rec->size(), 3u);  // the depth frame 30 ms from any colour is skipped
  EXPECT_NEAR(rec->info(0).timestamp_s, kT0, 1e-6);
  EXPECT_NEAR(rec->info(1).timestamp_s, kT0 + 0.1, 1e-6);
  EXPECT_NEAR(rec->info(2).timestamp_s, kT0 + 0.3, 1e-6);
  EXPECT_EQ(rec->info(1).name, stamp(kT0 + 0.1));
  EXPECT_EQ(rec->info(1).color_path, dir / ("rgb/" + stamp(kT0 + 0.085) + ".png"));
  EXPECT_EQ(rec->info(2).color_path, dir / ("rgb/" + stamp(kT0 + 0.310) + ".png"));
  bool noted = false;
  for (const auto& n : rec->notes()) noted |= n.find("1 depth images have no colour") != std::string::npos;
  EXPECT_TRUE(noted);

  // Ground truth: frames 0 and 1 fall between samples; frame 2 is after the last.
  EXPECT_EQ(rec->groundTruthCount(), 2u);
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(rec->info(i).T_world_camera) << i;
    const Eigen::Isometry3d& T = *rec->info(i).T_world_camera;
    const double dt = 0.1 * i;
    EXPECT_NEAR(T.translation().x(), 2 * dt, 1e-5);
    EXPECT_NEAR(T.translation().y(), 0.5, 1e-9);
    EXPECT_NEAR(T.translation().z(), 1.5, 1e-9);
    const Eigen::AngleAxisd aa(T.linear());
    EXPECT_NEAR(aa.angle(), dt, 1e-5);
    if (i) {
      EXPECT_GT(aa.axis().z(), 0.999);
    }
  }
  EXPECT_FALSE(rec->info(2).T_world_camera);

  const RgbdCalibration& c = rec->calibration();
  EXPECT_DOUBLE_EQ(c.depth_units_per_m, 5000);
  EXPECT_EQ(c.depth.width, kW);
  EXPECT_EQ(c.depth.height, kH);
  EXPECT_DOUBLE_EQ(c.depth.fx, 525);
  EXPECT_DOUBLE_EQ(c.depth.cx, (kW - 1) / 2.0);
  EXPECT_TRUE(c.registered());

  const Frame f = rec->load(1);
  ASSERT_EQ(f.depth_raw.type(), CV_16UC1);
  EXPECT_EQ(f.color_bgr.at<cv::Vec3b>(5, 5)[0], 20);  // colour of the second rgb entry
  EXPECT_EQ(f.color_registered.data, f.color_bgr.data);
  OrganizedCloud cloud;
  BackProjector(c).run(f.depth_raw, &cloud);
  EXPECT_EQ(cloud.valid_count, kW * kH);
  for (int v = 0; v < kH; v += 7)
    for (int u = 0; u < kW; u += 3) {
      const double z = 1.0 + 0.005 * u;
      ASSERT_NEAR(cloud.at(u, v)[2], z, 1e-3) << u << "," << v;
      ASSERT_NEAR(cloud.at(u, v)[0], (u - c.depth.cx) / c.depth.fx * z, 1e-3);
    }
}

TEST(TumRecording, WiderPairGapKeepsTheFrame) {
  TempDir tmp;
  RecordingOptions o;
  o.max_pair_gap_s = 0.04;
  EXPECT_EQ(openRecording(makeTum(tmp), o)->size(), 4u);
}

TEST(TumRecording, MalformedListsNameTheFile) {
  TempDir tmp;
  const fs::path dir = makeTum(tmp);
  writeText(dir / "depth.txt", "# depth\n" + stamp(kT0) + " depth/a.png\n" + "oops depth/b.png\n");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "depth.txt").string() + ":3", "'oops'");
  writeText(dir / "depth.txt", stamp(kT0) + " depth/" + stamp(kT0) + ".png\n");
  writeText(dir / "groundtruth.txt", stamp(kT0) + " 0 0 0 0 0 0\n");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "groundtruth.txt").string() + ":1", "expected 8 values");
  fs::remove(dir / "depth.txt");
  EXPECT_INPUT_ERROR(openRecording(dir, withFormat("tum")), (dir / "depth.txt").string(), "does not exist");
}

TEST(TumRecording, NoColourWithinGapIsAnError) {
  TempDir tmp;
  const fs::path dir = makeTum(tmp);
  writeText(dir / "rgb.txt", stamp(kT0 + 5) + " rgb/none.png\n");
  EXPECT_INPUT_ERROR(openRecording(dir), dir.string(), "no depth image has a colour image within 20 ms");
}

TEST(TumRecording, CorruptFrameNamesTheFile) {
  TempDir tmp;
  const fs::path dir = makeTum(tmp);
  const fs::path d1 = dir / ("depth/" + stamp(kT0 + 0.1) + ".png");
  auto bytes = test::readBytes(d1);
  bytes.resize(bytes.size() / 2);
  test::writeBytes(d1, bytes);
  const auto rec = openRecording(dir);
  EXPECT_NO_THROW(rec->load(0));
  EXPECT_INPUT_ERROR(rec->load(1), d1.string(), "truncated");
  EXPECT_INPUT_ERROR(rec->load(3), "frame 3 does not exist");
  EXPECT_INPUT_ERROR(scanDepthStats(*rec), d1.string());
}

// ---------------------------------------------------------------- 7-Scenes

// Two frames, 80x60, K with f = 70; frame 0 is 1500 mm with a 5x5 block of
// 65535 and a zero top row; frame 1 is a ramp 800 + 10 u mm.
fs::path makeSevenScenes(const TempDir& tmp) {
  const fs::path dir = tmp / "seq-01";
  cv::Mat d0(kH, kW, CV_16UC1, cv::Scalar(1500));
  d0(cv::Rect(10, 10, 5, 5)).setTo(65535);
  d0.row(0).setTo(0);
  cv::Mat d1(kH, kW, CV_16UC1);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) d1.at<uint16_t>(v, u) = uint16_t(800 + 10 * u);
  writePng(dir / "frame-000000.depth.png", d0);
  writePng(dir / "frame-000001.depth.png", d1);
  writePng(dir / "frame-000000.color.png", solidColor(30));
  writePng(dir / "frame-000001.color.png", solidColor(60));
  writeText(dir / "frame-000000.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  writeText(dir / "frame-000001.pose.txt",
            "9.9980e-01\t0\t0\t0.25\t\n0\t9.9990e-01\t0\t-0.5\t\n0\t0\t9.9970e-01\t1\t\n0\t0\t0\t1\t\n");
  writeText(dir / "camera-intrinsics.txt", "7.0e+01 0.0e+00 4.0e+01\n0.0e+00 7.0e+01 3.0e+01\n0 0 1\n");
  writeText(dir / "gravity-direction.txt", "0 1 0\n");
  return dir;
}

TEST(SevenScenesRecording, OpensFramesPosesAndIntrinsics) {
  TempDir tmp;
  const fs::path dir = makeSevenScenes(tmp);
  EXPECT_EQ(detectFormat(dir), "7scenes");
  const auto rec = openRecording(dir);
  EXPECT_EQ(rec->format(), "7scenes");
  ASSERT_EQ(rec->size(), 2u);
  EXPECT_EQ(rec->info(1).name, "frame-000001");
  EXPECT_EQ(rec->info(1).depth_path, dir / "frame-000001.depth.png");
  EXPECT_EQ(rec->info(1).color_path, dir / "frame-000001.color.png");
  EXPECT_NEAR(rec->info(1).timestamp_s, 1 / 30.0, 1e-12);
  EXPECT_EQ(rec->groundTruthCount(), 2u);
  const Eigen::Isometry3d T1 = *rec->info(1).T_world_camera;
  EXPECT_TRUE(T1.translation().isApprox(Eigen::Vector3d(0.25, -0.5, 1)));
  EXPECT_TRUE((T1.linear().transpose() * T1.linear()).isApprox(Eigen::Matrix3d::Identity(), 1e-9));
  EXPECT_TRUE(T1.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-9));

  const RgbdCalibration& c = rec->calibration();
  EXPECT_EQ(c.depth.width, kW);
  EXPECT_EQ(c.depth.height, kH);
  EXPECT_DOUBLE_EQ(c.depth.fx, 70);
  EXPECT_DOUBLE_EQ(c.depth.cx, 40);
  EXPECT_DOUBLE_EQ(c.depth.cy, 30);
  EXPECT_DOUBLE_EQ(c.depth_units_per_m, 1000);
  EXPECT_EQ(c.depth_invalid_at_or_above, 65535);

  const Frame f = rec->load(0);
  OrganizedCloud cloud;
  BackProjector(c).run(f.depth_raw, &cloud);
  EXPECT_EQ(cloud.valid_count, kW * kH - 25 - kW);  // 65535 and 0 are both holes
  EXPECT_TRUE(std::isnan(cloud.at(12, 12)[2]));
  EXPECT_NEAR(cloud.at(40, 30)[2], 1.5, 1e-6);
  EXPECT_EQ(f.color_bgr.at<cv::Vec3b>(0, 0)[0], 30);
}

TEST(SevenScenesRecording, DepthStatsIgnore65535) {
  TempDir tmp;
  const auto rec = openRecording(makeSevenScenes(tmp));
  size_t last_done = 0, last_total = 0;
  const DepthStats s = scanDepthStats(*rec, 1, 2, [&](size_t done, size_t total) {
    last_done = done, last_total = total;
  });
  EXPECT_EQ(s.frames_scanned, 2u);
  EXPECT_EQ(s.min_raw, 800);
  EXPECT_EQ(s.max_raw, 800 + 10 * (kW - 1));
  EXPECT_NEAR(s.valid_fraction, double(2 * kW * kH - 25 - kW) / (2 * kW * kH), 1e-12);
  EXPECT_DOUBLE_EQ(s.max_m, 1.59);
  EXPECT_EQ(s.median_raw, 1500);  // more than half of the valid readings are 1500
  EXPECT_EQ(last_done, 2u);
  EXPECT_EQ(last_total, 2u);
  const DepthStats first = scanDepthStats(*rec, 2, 1);  // frame 0 only
  EXPECT_EQ(first.frames_scanned, 1u);
  EXPECT_EQ(first.min_raw, 1500);
  EXPECT_EQ(first.max_raw, 1500);
}

TEST(SevenScenesRecording, CalibrationFileRegistersColour) {
  TempDir tmp;
  const fs::path dir = makeSevenScenes(tmp);
  // Colour with a horizontal ramp, so a shift is visible.
  cv::Mat ramp(kH, kW, CV_8UC3);
  for (int u = 0; u < kW; ++u) ramp.col(u).setTo(cv::Scalar(3 * u, 0, 0));
  writePng(dir / "frame-000000.color.png", ramp);
  writeText(tmp / "kinect.json", R"({"comment": "test",
    "color_intrinsics": {"width": 80, "height": 60, "fx": 60, "fy": 60, "cx": 40, "cy": 30},
    "T_color_depth": {"translation_m": [0.025, 0, 0], "rotation_xyzw": [0, 0, 0, 1]}})");
  RecordingOptions o;
  o.calibration_file = tmp / "kinect.json";
  const auto rec = openRecording(dir, o);
  EXPECT_FALSE(rec->calibration().registered());
  EXPECT_DOUBLE_EQ(rec->calibration().color.fx, 60);
  EXPECT_DOUBLE_EQ(rec->calibration().depth.fx, 70);  // from camera-intrinsics.txt
  const Frame f = rec->load(0);
  ASSERT_EQ(f.color_registered.size(), f.depth_raw.size());
  EXPECT_NE(f.color_registered.data, f.color_bgr.data);
  EXPECT_GT(cv::norm(f.color_registered, f.color_bgr, cv::NORM_L1), 0);
  // Depth pixel (50, 30) at 1.5 m: colour u = 60 * ((50 - 40) / 70 * 1.5 + 0.025) / 1.5 + 40.
  const double uc = 60 * ((50 - 40) / 70.0 * 1.5 + 0.025) / 1.5 + 40;
  EXPECT_NEAR(f.color_registered.at<cv::Vec3b>(30, 50)[0], 3 * uc, 1.01);
  EXPECT_EQ(f.color_registered.at<cv::Vec3b>(0, 50), cv::Vec3b(0, 0, 0));  // no depth there

  writeText(tmp / "kinect.json", R"({"depth_unit": 1000})");
  EXPECT_INPUT_ERROR(openRecording(dir, o), (tmp / "kinect.json").string(), "unknown key");
  o.calibration_file = tmp / "missing.json";
  EXPECT_INPUT_ERROR(openRecording(dir, o), (tmp / "missing.json").string(), "does not exist");
}

TEST(SevenScenesRecording, MalformedPoseNamesThatFile) {
  TempDir tmp;
  const fs::path dir = makeSevenScenes(tmp);
  writeText(dir / "frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 zero\n0 0 0 1\n");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "frame-000001.pose.txt").string() + ":3", "'zero'");
  writeText(dir / "frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "frame-000001.pose.txt").string(), "ends early");
  writeText(dir / "frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n1 0 0 1\n");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "frame-000001.pose.txt").string(), "last row");
}

TEST(SevenScenesRecording, MissingPoseAndColourFiles) {
  TempDir tmp;
  const fs::path dir = makeSevenScenes(tmp);
  fs::remove(dir / "frame-000001.pose.txt");
  const auto rec = openRecording(dir);
  EXPECT_EQ(rec->groundTruthCount(), 1u);
  EXPECT_FALSE(rec->info(1).T_world_camera);
  fs::remove(dir / "frame-000001.color.png");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "frame-000001.color.png").string(), "does not exist");
}

TEST(SevenScenesRecording, DefaultIntrinsicsWithoutCameraFile) {
  TempDir tmp;
  const fs::path dir = makeSevenScenes(tmp);
  fs::remove(dir / "camera-intrinsics.txt");
  const auto rec = openRecording(dir);
  EXPECT_DOUBLE_EQ(rec->calibration().depth.fx, 585);
  writeText(dir / "camera-intrinsics.txt", "70 0 40\n0 70 30\n");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "camera-intrinsics.txt").string(), "ends early");
}

TEST(SevenScenesRecording, ColourDepthSizeMismatchNamesTheFile) {
  TempDir tmp;
  const fs::path dir = makeSevenScenes(tmp);
  writePng(dir / "frame-000001.color.png", solidColor(60, 40, 30));
  const auto rec = openRecording(dir);
  EXPECT_NO_THROW(rec->load(0));
  EXPECT_INPUT_ERROR(rec->load(1), (dir / "frame-000001.color.png").string(), "40x30", "80x60");
}

TEST(SevenScenesRecording, DepthSizeMismatchNamesTheFile) {
  TempDir tmp;
  const fs::path dir = makeSevenScenes(tmp);
  writePng(dir / "frame-000001.depth.png", cv::Mat(30, 40, CV_16UC1, cv::Scalar(1000)));
  const auto rec = openRecording(dir);
  EXPECT_INPUT_ERROR(rec->load(1), (dir / "frame-000001.depth.png").string(), "40x30");
  // The first frame is checked when opening.
  writePng(dir / "frame-000000.depth.png", cv::Mat(30, 40, CV_16UC1, cv::Scalar(1000)));
  writeText(dir / "camera-intrinsics.txt", "70 0 40\n0 70 30\n0 0 1\n");
  RecordingOptions o;
  writeText(tmp / "calib.json",
            R"({"depth_intrinsics": {"width": 80, "height": 60, "fx": 70, "fy": 70, "cx": 40, "cy": 30}})");
  o.calibration_file = tmp / "calib.json";
  EXPECT_INPUT_ERROR(openRecording(dir, o), (dir / "frame-000000.depth.png").string(), "40x30", "80x60");
}

TEST(SevenScenesRecording, ConcurrentLoadsAgree) {
  TempDir tmp;
  const auto rec = openRecording(makeSevenScenes(tmp));
  std::vector<int> sums(4, 0);
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t)
    pool.emplace_back([&, t] { sums[t] = int(cv::sum(rec->load(t % 2).depth_raw)[0] / 1000); });
  for (auto& th : pool) th.join();
  EXPECT_EQ(sums[0], sums[2]);
  EXPECT_EQ(sums[1], sums[3]);
  EXPECT_NE(sums[0], sums[1]);
}

// ---------------------------------------------------------- ICL / Open3D

fs::path makeIcl(const TempDir& tmp) {
  const fs::path dir = tmp / "livingroom";
  for (int i = 0; i < 3; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%05d.png", i);
    writePng(dir / "depth" / name, planeDepth(1000));
    writePng(dir / "image" / name, solidColor(uint8_t(40 + i)));
  }
  writeText(dir / "camera_intrinsic.json",
            R"({"width": 80, "height": 60, "intrinsic_matrix": [60, 0, 0, 0, 61, 0, 39.5, 29.5, 1]})");
  writeText(dir / "trajectory.log",
            "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
            "2 2 3\n1 0 0 0.5\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  return dir;
}

TEST(IclRecording, OpensImagesIntrinsicsAndLog) {
  TempDir tmp;
  const fs::path dir = makeIcl(tmp);
  EXPECT_EQ(detectFormat(dir), "icl");
  const auto rec = openRecording(dir);
  EXPECT_EQ(rec->format(), "icl");
  ASSERT_EQ(rec->size(), 3u);
  EXPECT_EQ(rec->info(2).depth_path, dir / "depth" / "00002.png");
  EXPECT_EQ(rec->info(2).color_path, dir / "image" / "00002.png");
  EXPECT_EQ(rec->info(2).name, "00002");
  const RgbdCalibration& c = rec->calibration();
  EXPECT_DOUBLE_EQ(c.depth.fx, 60);
  EXPECT_DOUBLE_EQ(c.depth.fy, 61);
  EXPECT_DOUBLE_EQ(c.depth.cx, 39.5);
  EXPECT_DOUBLE_EQ(c.depth.cy, 29.5);
  EXPECT_DOUBLE_EQ(c.depth_units_per_m, 1000);
  EXPECT_EQ(rec->groundTruthCount(), 2u);
  EXPECT_TRUE(rec->info(0).T_world_camera);
  EXPECT_FALSE(rec->info(1).T_world_camera);  // the log has frames 0 and 2
  EXPECT_NEAR(rec->info(2).T_world_camera->translation().x(), 0.5, 1e-12);
  const Frame f = rec->load(2);
  EXPECT_EQ(f.color_bgr.at<cv::Vec3b>(1, 1)[0], 42);
  OrganizedCloud cloud;
  BackProjector(c).run(f.depth_raw, &cloud);
  EXPECT_NEAR(cloud.at(20, 10)[2], 1.1, 1e-3);
}

TEST(IclRecording, MatchFileAndColorFolder) {
  TempDir tmp;
  const fs::path dir = makeIcl(tmp);
  fs::rename(dir / "image", dir / "color");
  writeText(dir / "rgbd.match", "depth/00000.png color/00002.png\ndepth/00001.png color/00001.png\n");
  const auto rec = openRecording(dir);
  ASSERT_EQ(rec->size(), 2u);
  EXPECT_EQ(rec->info(0).color_path, dir / "color/00002.png");
  writeText(dir / "rgbd.match", "depth/00000.png\n");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "rgbd.match").string() + ":1", "expected 2 values");
}

TEST(IclRecording, MalformedFilesNameTheFile) {
  TempDir tmp;
  const fs::path dir = makeIcl(tmp);
  writePng(dir / "depth" / "00003.png", planeDepth(1000));
  EXPECT_INPUT_ERROR(openRecording(dir), dir.string(), "4 depth images but 3 colour images");
  fs::remove(dir / "depth" / "00003.png");
  writeText(dir / "trajectory.log", "0 0 1\n1 0 0 0\n0 1 0 0\n");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "trajectory.log").string(), "ends early");
  fs::remove(dir / "trajectory.log");
  writeText(dir / "camera_intrinsic.json", R"({"width": 80, "height": 60})");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "camera_intrinsic.json").string(), "intrinsic_matrix");
  writeText(dir / "camera_intrinsic.json",
            R"({"width": 640, "height": 480, "intrinsic_matrix": [60, 0, 0, 0, 61, 0, 39.5, 29.5, 1]})");
  EXPECT_INPUT_ERROR(openRecording(dir), (dir / "depth" / "00000.png").string(), "80x60", "640x480");
}

TEST(IclRecording, UnpaddedNumbersSortNumerically) {
  // ICL-NUIM also ships 0.png ... 1508.png; name order would pair frame 2
  // with the pose of frame 10.
  TempDir tmp;
  const fs::path dir = tmp / "icl-unpadded";
  std::string log;
  for (int i = 0; i <= 11; ++i) {
    writePng(dir / "depth" / (std::to_string(i) + ".png"), planeDepth(1000, 8, 6));
    writePng(dir / "image" / (std::to_string(i) + ".png"), solidColor(uint8_t(i), 8, 6));
    log += std::to_string(i) + " " + std::to_string(i) + " " + std::to_string(i + 1) + "\n1 0 0 " +
           std::to_string(i) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  }
  writeText(dir / "trajectory.log", log);
  const auto rec = openRecording(dir);
  ASSERT_EQ(rec->size(), 12u);
  for (size_t i = 0; i < rec->size(); ++i) {
    EXPECT_EQ(rec->info(i).depth_path.filename(), std::to_string(i) + ".png");
    EXPECT_EQ(rec->info(i).color_path.filename(), std::to_string(i) + ".png");
    EXPECT_DOUBLE_EQ(rec->info(i).T_world_camera->translation().x(), double(i));
  }
}

// -------------------------------------------------------------- pair files

TEST(PairRecording, TumPrefixMeans5000UnitsPerMetre) {
  TempDir tmp;
  writePng(tmp / "TUM_depth.png", planeDepth(5000));
  writePng(tmp / "TUM_color.png", solidColor(77));
  EXPECT_EQ(detectFormat(tmp / "TUM_depth.png"), "pair");
  const auto rec = openRecording(tmp / "TUM_depth.png");
  EXPECT_EQ(rec->format(), "tum-frame");
  ASSERT_EQ(rec->size(), 1u);
  EXPECT_DOUBLE_EQ(rec->calibration().depth_units_per_m, 5000);
  EXPECT_EQ(rec->info(0).color_path, tmp / "TUM_color.png");
  const Frame f = rec->load(0);
  EXPECT_EQ(f.color_bgr.at<cv::Vec3b>(0, 0)[0], 77);
  OrganizedCloud cloud;
  BackProjector(rec->calibration()).run(f.depth_raw, &cloud);
  EXPECT_NEAR(cloud.at(60, 5)[2], 1.3, 1e-3);
  RecordingOptions o;
  o.depth_units_per_m = 1000;
  EXPECT_DOUBLE_EQ(openRecording(tmp / "TUM_depth.png", o)->calibration().depth_units_per_m, 1000);
}

TEST(PairRecording, OtherNamesAreMillimetres) {
  TempDir tmp;
  writePng(tmp / "scan.depth.png", planeDepth(1000));
  writePng(tmp / "scan.color.png", solidColor(5));
  const auto rec = openRecording(tmp / "scan.depth.png");
  EXPECT_EQ(rec->format(), "pair");
  EXPECT_DOUBLE_EQ(rec->calibration().depth_units_per_m, 1000);
  EXPECT_EQ(rec->info(0).color_path, tmp / "scan.color.png");
  EXPECT_DOUBLE_EQ(rec->calibration().depth.fx, 525.0 * kW / 640);
  // "tum" inside another word is not a TUM frame.
  writePng(tmp / "costume_depth.png", planeDepth(1000));
  EXPECT_DOUBLE_EQ(openRecording(tmp / "costume_depth.png")->calibration().depth_units_per_m, 1000);
  // --format tum on a single file is a TUM frame.
  EXPECT_DOUBLE_EQ(openRecording(tmp / "scan.depth.png", withFormat("tum"))->calibration().depth_units_per_m,
                   5000);
}

TEST(PairRecording, DepthOnlyAndBadFiles) {
  TempDir tmp;
  writePng(tmp / "lonely_depth.png", planeDepth(1000));
  const auto rec = openRecording(tmp / "lonely_depth.png");
  EXPECT_TRUE(rec->info(0).color_path.empty());
  const Frame f = rec->load(0);
  EXPECT_TRUE(f.color_bgr.empty());
  EXPECT_FALSE(f.depth_raw.empty());
  writePng(tmp / "color8_depth.png", solidColor(1));
  EXPECT_INPUT_ERROR(openRecording(tmp / "color8_depth.png")->load(0), "color8_depth.png", "16-bit");
  test::writeText(tmp / "text_depth.png", "not an image\n");
  EXPECT_INPUT_ERROR(openRecording(tmp / "text_depth.png"), "text_depth.png", "not a PNG");
}

// ------------------------------------------------------------ detection

TEST(DetectFormat, EmptyUnknownAndMissing) {
  TempDir tmp;
  fs::create_directory(tmp / "empty");
  EXPECT_INPUT_ERROR(detectFormat(tmp / "empty"), (tmp / "empty").string(), "folder is empty", "TUM RGB-D",
                     "7-Scenes", "ICL-NUIM", "depth image file");
  test::writeText(tmp / "other" / "notes.txt", "hello\n");
  EXPECT_INPUT_ERROR(detectFormat(tmp / "other"), (tmp / "other").string(), "unknown recording format",
                     "rgb.txt", "frame-NNNNNN.depth.png", "depth/");
  EXPECT_INPUT_ERROR(openRecording(tmp / "other"), (tmp / "other").string(), "unknown recording format");
  EXPECT_INPUT_ERROR(detectFormat(tmp / "missing"), (tmp / "missing").string(), "does not exist");
  EXPECT_INPUT_ERROR(openRecording(tmp / "missing", withFormat("7scenes")), "does not exist");
}

TEST(DetectFormat, UnknownFormatNameListsTheFormats) {
  TempDir tmp;
  const fs::path dir = makeSevenScenes(tmp);
  EXPECT_INPUT_ERROR(openRecording(dir, withFormat("bogus")), "unknown format 'bogus'",
                     "tum, 7scenes, icl, pair");
  EXPECT_EQ(recordingFormats(), (std::vector<std::string>{"tum", "7scenes", "icl", "pair"}));
  EXPECT_INPUT_ERROR(openRecording(dir, withFormat("icl")), "depth");
}

TEST(DetectFormat, SevenScenesFolderWithNoFrames) {
  TempDir tmp;
  test::writeText(tmp / "x" / "frame-abc.depth.png", "");
  EXPECT_INPUT_ERROR(openRecording(tmp / "x", withFormat("7scenes")), "no frame-NNNNNN.depth.png");
  // Non-ASCII names beside the frames are ignored, not misread.
  const fs::path dir = makeSevenScenes(tmp);
  test::writeText(dir / "frame-\xC3\xA9\xC3\xA9.depth.png", "");
  EXPECT_EQ(openRecording(dir)->size(), 2u);
}

}  // namespace
}  // namespace facet
