// The text parsers of core/text_formats.h through their stream overloads:
// values a user relies on, and for malformed input an InputError that names
// the source (and for line formats the line).
#include "core/text_formats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "test_support.h"

namespace facet {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<StampedFile> tumList(const std::string& s) {
  std::istringstream in(s);
  return readTumFileList(in, "rgb.txt");
}
std::vector<StampedPose> tumTraj(const std::string& s) {
  std::istringstream in(s);
  return readTumTrajectory(in, "groundtruth.txt");
}
Eigen::Isometry3d pose(const std::string& s) {
  std::istringstream in(s);
  return readPoseMatrix(in, "frame-000007.pose.txt");
}
PinholeIntrinsics kMatrix(const std::string& s, int w = 640, int h = 480) {
  std::istringstream in(s);
  return readIntrinsicsMatrix(in, "camera-intrinsics.txt", w, h);
}
std::map<int, Eigen::Isometry3d> redwood(const std::string& s) {
  std::istringstream in(s);
  return readRedwoodLog(in, "trajectory.log");
}
PinholeIntrinsics open3d(const std::string& s) {
  std::istringstream in(s);
  return readOpen3dIntrinsics(in, "camera.json");
}
RgbdCalibration calib(const std::string& s, const RgbdCalibration& base = {}) {
  std::istringstream in(s);
  return readCalibrationJson(in, "calib.json", base);
}

void expectRotation(const Eigen::Matrix3d& R, double tol = 1e-9) {
  EXPECT_TRUE((R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), tol))
      << "R^T R =\n" << R.transpose() * R;
  EXPECT_NEAR(R.determinant(), 1.0, tol);
}

// ---------------------------------------------------------------- TUM lists

TEST(TumFileList, ParsesCommentsBlankLinesAndCrlf) {
  const auto files = tumList(
      "# color images\r\n"
      "# file: 'rgbd_dataset_freiburg1_xyz.bag'\r\n"
      "\r\n"
      "1305031102.175304 rgb/1305031102.175304.png\r\n"
      "   \t \r\n"
      "1305031102.211214\trgb/1305031102.211214.png\r\n"
      "1305031102.243211 rgb/1305031102.243211.png");  // no final newline
  ASSERT_EQ(files.size(), 3u);
  EXPECT_DOUBLE_EQ(files[0].timestamp_s, 1305031102.175304);
  EXPECT_EQ(files[0].file, "rgb/1305031102.175304.png");  // no '\r' left
  EXPECT_DOUBLE_EQ(files[1].timestamp_s, 1305031102.211214);
  EXPECT_EQ(files[1].file, "rgb/1305031102.211214.png");
  EXPECT_EQ(files[2].file, "rgb/1305031102.243211.png");
}

TEST(TumFileList, SortsByTimestamp) {
  const auto files = tumList("3.0 c.png\n1.0 a.png\n2.0 b.png\n");
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0].file, "a.png");
  EXPECT_EQ(files[1].file, "b.png");
  EXPECT_EQ(files[2].file, "c.png");
}

TEST(TumFileList, EmptyInputGivesNoEntries) {
  EXPECT_TRUE(tumList("").empty());
  EXPECT_TRUE(tumList("# only a comment\n\n").empty());
}

TEST(TumFileList, RejectsMalformedLines) {
  EXPECT_INPUT_ERROR(tumList("1.0 a.png\n1.0x b.png\n"), "rgb.txt:2", "expected a number", "1.0x");
  EXPECT_INPUT_ERROR(tumList("# c\nabc a.png\n"), "rgb.txt:2", "'abc'");
  EXPECT_INPUT_ERROR(tumList("1.0\n"), "rgb.txt:1", "expected 2 values", "found 1");
  EXPECT_INPUT_ERROR(tumList("1.0 a.png extra\n"), "rgb.txt:1", "found 3");
  EXPECT_INPUT_ERROR(tumList("nan a.png\n"), "rgb.txt:1", "not finite");
  EXPECT_INPUT_ERROR(tumList("\n\ninf a.png\n"), "rgb.txt:3", "not finite");
  EXPECT_INPUT_ERROR(tumList("-infinity a.png\n"), "rgb.txt:1", "not finite");
  EXPECT_INPUT_ERROR(tumList("+-5 a.png\n"), "rgb.txt:1", "expected a number");
  EXPECT_INPUT_ERROR(tumList("+ a.png\n"), "rgb.txt:1", "expected a number");
  EXPECT_INPUT_ERROR(tumList("1.0 /etc/passwd\n"), "rgb.txt:1", "relative");
  EXPECT_INPUT_ERROR(tumList("1.0 ../../secret.png\n"), "rgb.txt:1", "relative");
}

TEST(TumFileList, RejectsBinaryJunk) {
  EXPECT_INPUT_ERROR(tumList(std::string("1.0 a.png\n1.0 b\0c.png\n", 22)), "rgb.txt:2", "NUL");
  EXPECT_INPUT_ERROR(tumList("1.0 a.png\n" + std::string(70000, 'x') + "\n"), "rgb.txt:2",
                     "longer than");
}

TEST(TumFileList, AcceptsPlusSignAndExponent) {
  const auto files = tumList("+1.5e3 a.png\n");
  ASSERT_EQ(files.size(), 1u);
  EXPECT_DOUBLE_EQ(files[0].timestamp_s, 1500.0);
}

// ------------------------------------------------------------ TUM trajectory

TEST(TumTrajectory, ParsesPosesAsCameraToWorld) {
  const double s = std::sin(kPi / 4), c = std::cos(kPi / 4);  // 90 degrees about z
  std::ostringstream text;
  text.precision(17);
  text << "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
       << "1305031098.6659 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\r\n"
       << "1305031098.7659 1 2 3 0 0 " << s << " " << c << "\n";
  const auto traj = tumTraj(text.str());
  ASSERT_EQ(traj.size(), 2u);
  EXPECT_DOUBLE_EQ(traj[0].timestamp_s, 1305031098.6659);
  EXPECT_TRUE(traj[0].T_world_camera.translation().isApprox(Eigen::Vector3d(1.3405, 0.6266, 1.6575)));
  const Eigen::Quaterniond q0(-0.3248, 0.6574, 0.6126, -0.2949);
  EXPECT_TRUE(traj[0].T_world_camera.linear().isApprox(q0.normalized().toRotationMatrix(), 1e-12));
  expectRotation(traj[0].T_world_camera.linear());
  // The camera x axis maps to world y.
  const Eigen::Vector3d x_world = traj[1].T_world_camera.linear() * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(x_world.isApprox(Eigen::Vector3d::UnitY(), 1e-12)) << x_world.transpose();
  EXPECT_TRUE(traj[1].T_world_camera.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  // T_world_camera maps the camera origin to the camera position.
  EXPECT_TRUE((traj[1].T_world_camera * Eigen::Vector3d::Zero()).isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(TumTrajectory, NormalisesSlightlyOffQuaternionAndSorts) {
  const auto traj = tumTraj("2.0 0 0 0 0 0 0 1.02\n1.0 0 0 0 0.01 0 0 0.98\n");
  ASSERT_EQ(traj.size(), 2u);
  EXPECT_DOUBLE_EQ(traj[0].timestamp_s, 1.0);
  EXPECT_DOUBLE_EQ(traj[1].timestamp_s, 2.0);
  expectRotation(traj[0].T_world_camera.linear());
  EXPECT_TRUE(traj[1].T_world_camera.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(TumTrajectory, RejectsMalformedLines) {
  EXPECT_INPUT_ERROR(tumTraj("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0\n"), "groundtruth.txt:2", "expected 8 values",
                     "found 7");
  EXPECT_INPUT_ERROR(tumTraj("1 0 0 0 0 0 0 0\n"), "groundtruth.txt:1", "quaternion");
  EXPECT_INPUT_ERROR(tumTraj("1 0 0 0 2 0 0 1\n"), "groundtruth.txt:1", "quaternion");
  EXPECT_INPUT_ERROR(tumTraj("# h\n1 0 NaN 0 0 0 0 1\n"), "groundtruth.txt:2", "not finite");
  EXPECT_INPUT_ERROR(tumTraj("1 0 0 0 0 0 0 inf\n"), "groundtruth.txt:1", "not finite");
  EXPECT_INPUT_ERROR(tumTraj("1 0 0 0 0 0 0 1e999\n"), "groundtruth.txt:1");
  EXPECT_INPUT_ERROR(tumTraj("1 0 0 zero 0 0 0 1\n"), "groundtruth.txt:1", "'zero'");
}

// ---------------------------------------------------------------- pose.txt

// frame-000000.pose.txt of 7-Scenes redkitchen seq-01, as shipped (tabs,
// trailing whitespace, columns of norm ~0.9998).
const char* kSevenScenesPose =
    "9.093128999999999795e-01\t2.726222899999999894e-01\t-3.142243299999999961e-01\t-3.404563400000000239e-01\t\n"
    "-2.724861800000000223e-01\t9.610497999999999541e-01\t4.527962600000000337e-02\t1.646981800000000065e-02\t\n"
    "3.143392500000000145e-01\t4.444964600000000238e-02\t9.482093499999999509e-01\t2.965691699999999931e-01\t\n"
    "0.000000000000000000e+00\t0.000000000000000000e+00\t0.000000000000000000e+00\t1.000000000000000000e+00\t\n";

TEST(PoseMatrix, OrthonormalisesSevenScenesRotation) {
  const Eigen::Isometry3d T = pose(kSevenScenesPose);
  expectRotation(T.linear());
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(-0.34045634, 0.016469818, 0.29656917), 1e-12));
  EXPECT_DOUBLE_EQ(T.matrix()(3, 3), 1.0);
  Eigen::Matrix3d raw;
  raw << 0.9093129, 0.27262229, -0.31422433, -0.27248618, 0.9610498, 0.045279626, 0.31433925,
      0.044449646, 0.94820935;
  // Close to the file's numbers, but not the same: the file is not orthonormal.
  EXPECT_LT((T.linear() - raw).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT((raw.transpose() * raw - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(PoseMatrix, NearestRotationOfScaledColumnsIsTheRotation) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Matrix3d scaled = R;
  scaled.col(0) *= 0.9997;
  scaled.col(1) *= 0.9999;
  scaled.col(2) *= 0.9998;
  std::ostringstream text;
  text.precision(17);
  text << "# written by a test\n";
  for (int r = 0; r < 3; ++r)
    text << scaled(r, 0) << " " << scaled(r, 1) << " " << scaled(r, 2) << " " << (r + 1) * 0.5 << "\r\n";
  text << "0 0 0 1\n\n";
  const Eigen::Isometry3d T = pose(text.str());
  expectRotation(T.linear());
  EXPECT_LT((T.linear() - R).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0.5, 1.0, 1.5)));
}

TEST(PoseMatrix, RejectsMalformedMatrices) {
  const std::string src = "frame-000007.pose.txt";
  EXPECT_INPUT_ERROR(pose("1 0 0 0\n0 1 0 0\n0 0 1 0\n"), src, "ends early", "found 3");
  EXPECT_INPUT_ERROR(pose(""), src, "ends early");
  EXPECT_INPUT_ERROR(pose("1 0 0 0\n0 1 0\n0 0 1 0\n0 0 0 1\n"), src + ":2", "expected 4 values");
  EXPECT_INPUT_ERROR(pose("1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1 7\n"), src + ":4", "found 5");
  EXPECT_INPUT_ERROR(pose("1 0 0 0\n0 1 0 0\n0 0 1 x\n0 0 0 1\n"), src + ":3", "'x'");
  EXPECT_INPUT_ERROR(pose("1 0 0 0\n0 1 0 0\n0 0 1 nan\n0 0 0 1\n"), src + ":3", "not finite");
  EXPECT_INPUT_ERROR(pose("1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n"), src, "last row");
  EXPECT_INPUT_ERROR(pose("1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 2\n"), src, "last row");
  EXPECT_INPUT_ERROR(pose("2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 1\n"), src, "not a rotation");
  EXPECT_INPUT_ERROR(pose("1 0 0 0\n0 1 0 0\n0 0 -1 0\n0 0 0 1\n"), src, "not a rotation");  // mirror
  EXPECT_INPUT_ERROR(pose("0 0 0 0\n0 0 0 0\n0 0 0 0\n0 0 0 1\n"), src, "not a rotation");
  EXPECT_INPUT_ERROR(pose("1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1 0 0 0\n"), src + ":5", "unexpected data");
  EXPECT_INPUT_ERROR(pose("1e308 1e308 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"), src, "not a rotation");
}

// ---------------------------------------------------- camera-intrinsics.txt

TEST(IntrinsicsMatrix, ParsesSevenScenesK) {
  const PinholeIntrinsics k = kMatrix(
      "5.850000000000000000e+02 0.000000000000000000e+00 3.200000000000000000e+02\n"
      "0.000000000000000000e+00 5.850000000000000000e+02 2.400000000000000000e+02\n"
      "0.000000000000000000e+00 0.000000000000000000e+00 1.000000000000000000e+00\n",
      640, 480);
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_DOUBLE_EQ(k.fx, 585.0);
  EXPECT_DOUBLE_EQ(k.fy, 585.0);
  EXPECT_DOUBLE_EQ(k.cx, 320.0);
  EXPECT_DOUBLE_EQ(k.cy, 240.0);
  const PinholeIntrinsics k2 = kMatrix("# K\r\n517.3 0 318.6\r\n0 516.5 255.3\r\n0 0 1\r\n", 320, 240);
  EXPECT_DOUBLE_EQ(k2.fy, 516.5);
  EXPECT_DOUBLE_EQ(k2.cy, 255.3);
  EXPECT_EQ(k2.width, 320);
}

TEST(IntrinsicsMatrix, RejectsMalformedMatrices) {
  const std::string src = "camera-intrinsics.txt";
  EXPECT_INPUT_ERROR(kMatrix("585 0 320\n0 585 240\n"), src, "ends early", "found 2");
  EXPECT_INPUT_ERROR(kMatrix("585 0 320\n0 585\n0 0 1\n"), src + ":2", "expected 3 values");
  EXPECT_INPUT_ERROR(kMatrix("585 0 320\n0 585 240\n0 0 1\n0 0 1\n"), src + ":4", "unexpected data");
  EXPECT_INPUT_ERROR(kMatrix("585 1 320\n0 585 240\n0 0 1\n"), src, "not a pinhole");
  EXPECT_INPUT_ERROR(kMatrix("585 0 320\n0 585 240\n0 0 2\n"), src, "not a pinhole");
  EXPECT_INPUT_ERROR(kMatrix("-585 0 320\n0 585 240\n0 0 1\n"), src, "focal");
  EXPECT_INPUT_ERROR(kMatrix("585 0 320\n0 0 240\n0 0 1\n"), src, "focal");
  EXPECT_INPUT_ERROR(kMatrix("585 0 inf\n0 585 240\n0 0 1\n"), src + ":1", "not finite");
  EXPECT_INPUT_ERROR(kMatrix("585 0 320\n0 585 240\n0 0 1\n", -640, 480), src, "image size");
  EXPECT_INPUT_ERROR(kMatrix("585 0 320\n0 585 240\n0 0 1\n", 640, 0), src, "image size");
}

// --------------------------------------------------------- Redwood .log

TEST(RedwoodLog, ParsesFramesByIndex) {
  const auto log = redwood(
      "0 0 1\n"
      "1 0 0 0.5\n0 1 0 0.25\n0 0 1 2\n0 0 0 1\n"
      "\r\n"
      "1 1 2\r\n"
      "0 -1 0 1\r\n1 0 0 2\r\n0 0 1 3\r\n0.0 0.0 0.0 1.0\r\n"
      "# trailing comment\n");
  ASSERT_EQ(log.size(), 2u);
  ASSERT_TRUE(log.count(0) && log.count(1));
  EXPECT_TRUE(log.at(0).translation().isApprox(Eigen::Vector3d(0.5, 0.25, 2)));
  EXPECT_TRUE(log.at(0).linear().isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(log.at(1).translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((log.at(1).linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(redwood("").empty());
}

TEST(RedwoodLog, RejectsMalformedLogs) {
  const std::string I = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  EXPECT_INPUT_ERROR(redwood("0 0\n" + I), "trajectory.log:1", "expected 3 values");
  EXPECT_INPUT_ERROR(redwood("-1 0 1\n" + I), "trajectory.log:1", "non-negative integer");
  EXPECT_INPUT_ERROR(redwood("1.5 0 1\n" + I), "trajectory.log:1", "non-negative integer");
  EXPECT_INPUT_ERROR(redwood("99999999999 0 1\n" + I), "trajectory.log:1", "non-negative integer");
  EXPECT_INPUT_ERROR(redwood("0 0 1\n" + I + "1 1 2\n1 0 0 0\n0 1 0 0\n"), "trajectory.log", "ends early",
                     "found 2");
  EXPECT_INPUT_ERROR(redwood("0 0 1\n" + I + "0 1 2\n" + I), "trajectory.log:6", "second pose");
  EXPECT_INPUT_ERROR(redwood("0 0 1\n" + I + "1 1 2\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 5\n"),
                     "trajectory.log:6", "last row");
  EXPECT_INPUT_ERROR(redwood("0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0 0\n0 0 0 1\n"), "trajectory.log:4",
                     "expected 4 values");
  EXPECT_INPUT_ERROR(redwood("0 0 1\n1 0 0 0\n0 3 0 0\n0 0 1 0\n0 0 0 1\n"), "trajectory.log:1",
                     "not a rotation");
}

// ---------------------------------------------------- Open3D intrinsics

const char* kOpen3dJson = R"({
	"width" : 640,
	"height" : 480,
	"intrinsic_matrix" :
	[
		525.0, 0, 0,
		0, 525.0, 0,
		319.5, 239.5, 1
	]
})";

TEST(Open3dIntrinsics, ParsesColumnMajorMatrix) {
  const PinholeIntrinsics k = open3d(kOpen3dJson);
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_DOUBLE_EQ(k.fx, 525.0);
  EXPECT_DOUBLE_EQ(k.fy, 525.0);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  const PinholeIntrinsics k2 = open3d(
      R"({"width": 320, "height": 240, "intrinsic_matrix": [500, 0, 0, 0, 510, 0, 160.5, 120.25, 1]})");
  EXPECT_DOUBLE_EQ(k2.fx, 500);
  EXPECT_DOUBLE_EQ(k2.fy, 510);
  EXPECT_DOUBLE_EQ(k2.cx, 160.5);
  EXPECT_DOUBLE_EQ(k2.cy, 120.25);
}

TEST(Open3dIntrinsics, RejectsMalformedJson) {
  const std::string m = R"("intrinsic_matrix": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1])";
  EXPECT_INPUT_ERROR(open3d("{\"width\": 640,"), "camera.json", "not valid JSON");
  EXPECT_INPUT_ERROR(open3d(""), "camera.json", "not valid JSON");
  EXPECT_INPUT_ERROR(open3d("[640, 480]"), "camera.json", "JSON object");
  EXPECT_INPUT_ERROR(open3d("{\"width\": \"640\", \"height\": 480, " + m + "}"), "camera.json",
                     "\"width\" is not a number");
  EXPECT_INPUT_ERROR(open3d("{\"width\": 640, " + m + "}"), "camera.json", "missing \"height\"");
  EXPECT_INPUT_ERROR(open3d("{\"width\": -640, \"height\": 480, " + m + "}"), "camera.json",
                     "\"width\" is not a valid size");
  EXPECT_INPUT_ERROR(open3d("{\"width\": 640.5, \"height\": 480, " + m + "}"), "camera.json", "valid size");
  EXPECT_INPUT_ERROR(open3d("{\"width\": 0, \"height\": 480, " + m + "}"), "camera.json", "image size");
  EXPECT_INPUT_ERROR(open3d(R"({"width": 640, "height": 480})"), "camera.json", "intrinsic_matrix");
  EXPECT_INPUT_ERROR(open3d(R"({"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, 525, 0, 319.5, 239.5]})"),
                     "camera.json", "array of 9");
  EXPECT_INPUT_ERROR(open3d(R"({"width": 640, "height": 480, "intrinsic_matrix": "525"})"), "camera.json",
                     "array of 9");
  EXPECT_INPUT_ERROR(open3d(R"({"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, "525", 0, 319.5, 239.5, 1]})"),
                     "camera.json", "non-number");
  EXPECT_INPUT_ERROR(open3d(R"({"width": 640, "height": 480, "intrinsic_matrix": [0, 0, 0, 0, 525, 0, 319.5, 239.5, 1]})"),
                     "camera.json", "focal");
  EXPECT_INPUT_ERROR(open3d(R"({"width": 640, "height": 480, "intrinsic_matrix": [1e999, 0, 0, 0, 525, 0, 319.5, 239.5, 1]})"),
                     "camera.json");
}

TEST(Open3dIntrinsics, RejectsRowMajorMatrix) {
  // Written row-major by mistake, cx and cy would silently read as 0.
  EXPECT_INPUT_ERROR(open3d(R"({"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1]})"),
                     "camera.json", "column-major");
}

// ----------------------------------------------------- Facet calibration

const char* kKinectCalib = R"({
  "comment": "Kinect v1 of 7-Scenes",
  "depth_intrinsics": {"width": 640, "height": 480, "fx": 598.84, "fy": 587.62, "cx": 320.0, "cy": 240.0},
  "color_intrinsics": {"width": 640, "height": 480, "fx": 532.57, "fy": 531.54, "cx": 320.0, "cy": 240.0},
  "T_color_depth": {"translation_m": [0.0234, 0.0062, 0.0105], "rotation_xyzw": [0, 0, 0, 1]},
  "depth_units_per_m": 1000
})";

TEST(CalibrationJson, ParsesFullFile) {
  RgbdCalibration base;
  base.depth_units_per_m = 5000;
  const RgbdCalibration c = calib(kKinectCalib, base);
  EXPECT_DOUBLE_EQ(c.depth.fx, 598.84);
  EXPECT_DOUBLE_EQ(c.depth.fy, 587.62);
  EXPECT_DOUBLE_EQ(c.color.fx, 532.57);
  EXPECT_DOUBLE_EQ(c.color.fy, 531.54);
  EXPECT_DOUBLE_EQ(c.color.cx, 320.0);
  EXPECT_EQ(c.color.width, 640);
  EXPECT_EQ(c.depth.height, 480);
  EXPECT_DOUBLE_EQ(c.depth_units_per_m, 1000);
  EXPECT_TRUE(c.T_color_depth.translation().isApprox(Eigen::Vector3d(0.0234, 0.0062, 0.0105)));
  EXPECT_TRUE(c.T_color_depth.linear().isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_FALSE(c.registered());
}

TEST(CalibrationJson, AppliesSubsetOverBase) {
  RgbdCalibration base;
  base.depth.fx = 585;
  base.color = base.depth;
  const RgbdCalibration c = calib(R"({"depth_units_per_m": 5000})", base);
  EXPECT_DOUBLE_EQ(c.depth_units_per_m, 5000);
  EXPECT_EQ(c.depth, base.depth);
  EXPECT_EQ(c.color, base.color);
  EXPECT_TRUE(c.registered());
  // rotation_xyzw may be left out (identity); a given one is normalised.
  const RgbdCalibration t = calib(R"({"T_color_depth": {"translation_m": [-0.025, 0, 0]}})", base);
  EXPECT_TRUE(t.T_color_depth.linear().isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_DOUBLE_EQ(t.T_color_depth.translation().x(), -0.025);
  const RgbdCalibration r = calib(
      R"({"T_color_depth": {"translation_m": [0, 0, 0], "rotation_xyzw": [0, 0, 0.7072, 0.7072]}})", base);
  expectRotation(r.T_color_depth.linear());
  EXPECT_TRUE((r.T_color_depth.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-9));
}

TEST(CalibrationJson, WriteThenReadRoundTrips) {
  std::istringstream in(kKinectCalib);
  RgbdCalibration c = readCalibrationJson(in, "calib.json", RgbdCalibration{});
  c.T_color_depth.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  std::stringstream out;
  writeCalibrationJson(out, c);
  const RgbdCalibration back = readCalibrationJson(out, "written.json", RgbdCalibration{});
  EXPECT_EQ(back.depth, c.depth);
  EXPECT_EQ(back.color, c.color);
  EXPECT_DOUBLE_EQ(back.depth_units_per_m, c.depth_units_per_m);
  EXPECT_TRUE(back.T_color_depth.isApprox(c.T_color_depth, 1e-12));
}

TEST(CalibrationJson, RejectsMalformedFiles) {
  const std::string k = R"({"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240})";
  EXPECT_INPUT_ERROR(calib(R"({"depth_units": 1000})"), "calib.json", "unknown key \"depth_units\"",
                     "depth_units_per_m");
  EXPECT_INPUT_ERROR(calib("{\"depth_intrinsics\": " + k), "calib.json", "not valid JSON");
  EXPECT_INPUT_ERROR(calib("42"), "calib.json", "JSON object");
  EXPECT_INPUT_ERROR(calib(R"({"depth_units_per_m": "1000"})"), "calib.json", "not a number");
  EXPECT_INPUT_ERROR(calib(R"({"depth_units_per_m": -1000})"), "calib.json", "positive");
  EXPECT_INPUT_ERROR(calib(R"({"depth_units_per_m": 0})"), "calib.json", "positive");
  EXPECT_INPUT_ERROR(calib(R"({"depth_intrinsics": [640, 480]})"), "calib.json", "JSON object");
  EXPECT_INPUT_ERROR(calib(R"({"color_intrinsics": {"width": 640, "height": 480, "fx": 500}})"), "calib.json",
                     "missing \"fy\"");
  EXPECT_INPUT_ERROR(calib(R"({"color_intrinsics": {"width": -640, "height": 480, "fx": 500, "fy": 500, "cx": 1, "cy": 1}})"),
                     "calib.json", "valid size");
  EXPECT_INPUT_ERROR(calib(R"({"color_intrinsics": {"width": 640, "height": 480, "fx": -5, "fy": 500, "cx": 1, "cy": 1}})"),
                     "calib.json", "focal");
  EXPECT_INPUT_ERROR(calib(R"({"color_intrinsics": {"width": true, "height": 480, "fx": 5, "fy": 500, "cx": 1, "cy": 1}})"),
                     "calib.json", "\"width\" is not a number");
  EXPECT_INPUT_ERROR(calib(R"({"T_color_depth": [0, 0, 0]})"), "calib.json", "translation_m");
  EXPECT_INPUT_ERROR(calib(R"({"T_color_depth": {"translation_m": [0, 0]}})"), "calib.json", "array of 3");
  EXPECT_INPUT_ERROR(calib(R"({"T_color_depth": {"translation_m": [0, "0", 0]}})"), "calib.json", "non-number");
  EXPECT_INPUT_ERROR(calib(R"({"T_color_depth": {"translation_m": [0, 0, 0], "rotation_xyzw": [0, 0, 0, 0]}})"),
                     "calib.json", "unit quaternion");
  EXPECT_INPUT_ERROR(calib(R"({"T_color_depth": {"translation_m": [0, 0, 0], "rotation_xyzw": [0, 0, 1]}})"),
                     "calib.json", "array of 4");
  EXPECT_INPUT_ERROR(calib(R"({"T_color_depth": {"translation_m": [1e999, 0, 0]}})"), "calib.json");
}

TEST(CalibrationJson, RejectsUnknownNestedKeys) {
  // A typo inside T_color_depth must not silently leave the rotation at identity.
  EXPECT_INPUT_ERROR(
      calib(R"({"T_color_depth": {"translation_m": [0, 0, 0], "rotation_wxyz": [1, 0, 0, 0]}})"),
      "calib.json", "unknown key", "rotation_wxyz");
  EXPECT_INPUT_ERROR(
      calib(R"({"depth_intrinsics": {"width": 640, "height": 480, "fx": 5, "fy": 5, "cx": 1, "cy": 1, "k1": 0.1}})"),
      "calib.json", "unknown key", "k1");
}

// ------------------------------------------------------------ interpolation

std::vector<StampedPose> twoPoses() {
  StampedPose a, b;
  a.timestamp_s = 10.0;
  b.timestamp_s = 10.2;
  b.T_world_camera.translation() = Eigen::Vector3d(1, 2, 3);
  b.T_world_camera.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return {a, b};
}

TEST(InterpolatePose, InterpolatesBetweenBracketingSamples) {
  const auto traj = twoPoses();
  Eigen::Isometry3d T;
  ASSERT_TRUE(interpolatePose(traj, 10.05, 0.2, &T));
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0.25, 0.5, 0.75), 1e-9)) << T.translation().transpose();
  const Eigen::AngleAxisd aa(T.linear());
  EXPECT_NEAR(aa.angle(), kPi / 8, 1e-9);
  EXPECT_TRUE(aa.axis().isApprox(Eigen::Vector3d::UnitZ(), 1e-9));
  expectRotation(T.linear());
}

TEST(InterpolatePose, ExactSampleAndOutOfRange) {
  const auto traj = twoPoses();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  ASSERT_TRUE(interpolatePose(traj, 10.2, 0.01, &T));
  EXPECT_TRUE(T.isApprox(traj[1].T_world_camera));
  ASSERT_TRUE(interpolatePose(traj, 10.0, 0.01, &T));
  EXPECT_TRUE(T.isApprox(traj[0].T_world_camera));
  const Eigen::Isometry3d sentinel = Eigen::Translation3d(7, 7, 7) * Eigen::Isometry3d::Identity();
  T = sentinel;
  EXPECT_FALSE(interpolatePose(traj, 9.99, 1.0, &T));  // before the first sample
  EXPECT_FALSE(interpolatePose(traj, 10.21, 1.0, &T));  // after the last
  EXPECT_FALSE(interpolatePose(traj, 10.1, 0.05, &T));  // samples too far apart
  EXPECT_FALSE(interpolatePose({}, 10.1, 1.0, &T));
  EXPECT_TRUE(T.isApprox(sentinel));  // untouched on failure
}

TEST(Orthonormalized, KeepsTranslationAndGivesProperRotation) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = 1.001 * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  M.topRightCorner<3, 1>() = Eigen::Vector3d(4, 5, 6);
  const Eigen::Isometry3d T = orthonormalized(M);
  expectRotation(T.linear());
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(4, 5, 6)));
  EXPECT_NEAR(Eigen::AngleAxisd(T.linear()).angle(), 0.3, 1e-12);
}

}  // namespace
}  // namespace facet
