// Readers for the text files of RGB-D recordings. Each has a stream overload
// (for tests and fuzzing; `source` names the stream in messages) and a path
// overload. All throw InputError naming file:line and the problem.
//
// Poses are camera-to-world, `T_world_camera`, in metres.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <istream>
#include <map>
#include <string>
#include <vector>

#include "core/camera.h"

namespace facet {

struct StampedFile {
  double timestamp_s = 0;
  std::string file;  // relative to the recording folder
};

struct StampedPose {
  double timestamp_s = 0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};

// TUM RGB-D "rgb.txt" / "depth.txt": lines "timestamp filename".
std::vector<StampedFile> readTumFileList(std::istream& in, const std::string& source);
std::vector<StampedFile> readTumFileList(const std::filesystem::path& path);

// TUM RGB-D "groundtruth.txt": "timestamp tx ty tz qx qy qz qw", sorted by time.
std::vector<StampedPose> readTumTrajectory(std::istream& in, const std::string& source);
std::vector<StampedPose> readTumTrajectory(const std::filesystem::path& path);

// A 4x4 homogeneous matrix as 16 numbers in 4 rows (7-Scenes "pose.txt").
// The rotation is orthonormalised (SVD): 7-Scenes rotations have column norms
// of 0.9997-0.9999, enough to read 1-2 degrees between identical poses.
Eigen::Isometry3d readPoseMatrix(std::istream& in, const std::string& source);
Eigen::Isometry3d readPoseMatrix(const std::filesystem::path& path);

// A 3x3 camera matrix K (7-Scenes "camera-intrinsics.txt"); width and height
// are not in the file and are taken from the arguments.
PinholeIntrinsics readIntrinsicsMatrix(std::istream& in, const std::string& source,
                                       int width, int height);
PinholeIntrinsics readIntrinsicsMatrix(const std::filesystem::path& path, int width, int height);

// Redwood / Open3D ".log" trajectory: "i j n" then a 4x4 camera-to-world.
// Returns frame index (the first number) -> pose.
std::map<int, Eigen::Isometry3d> readRedwoodLog(std::istream& in, const std::string& source);
std::map<int, Eigen::Isometry3d> readRedwoodLog(const std::filesystem::path& path);

// Open3D PinholeCameraIntrinsic JSON (width, height, column-major intrinsic_matrix).
PinholeIntrinsics readOpen3dIntrinsics(std::istream& in, const std::string& source);
PinholeIntrinsics readOpen3dIntrinsics(const std::filesystem::path& path);

// Facet's calibration JSON: any subset of
//   { "depth_intrinsics": {width, height, fx, fy, cx, cy},
//     "color_intrinsics": {...},
//     "T_color_depth": {"translation_m": [x,y,z], "rotation_xyzw": [x,y,z,w]},
//     "depth_units_per_m": 1000 }
// applied on top of `base` (what the recording's own files say).
RgbdCalibration readCalibrationJson(std::istream& in, const std::string& source,
                                    const RgbdCalibration& base);
RgbdCalibration readCalibrationJson(const std::filesystem::path& path,
                                    const RgbdCalibration& base);
void writeCalibrationJson(std::ostream& out, const RgbdCalibration& calib);

// Nearest-rotation orthonormalisation of a pose's rotation block (SVD).
Eigen::Isometry3d orthonormalized(const Eigen::Matrix4d& T);

// Pose at time t, interpolated (linear translation, slerp rotation) between
// the bracketing samples when both are within max_gap_s of t; empty otherwise.
bool interpolatePose(const std::vector<StampedPose>& trajectory, double t, double max_gap_s,
                     Eigen::Isometry3d* T_world_camera);

}  // namespace facet
