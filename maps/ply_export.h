// Export of a frame's coloured point cloud as binary little-endian PLY, which
// MeshLab, CloudCompare and Open3D read. Only valid points are written.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <opencv2/core.hpp>
#include <ostream>

#include "core/point_cloud.h"

namespace facet {

// `color_bgr` is on the depth grid (Frame::color_registered) or empty (grey).
// Points are transformed by T_out_camera (identity keeps the camera frame).
// Returns the number of points written.
size_t writePly(std::ostream& out, const OrganizedCloud& cloud, const cv::Mat& color_bgr,
                const Eigen::Isometry3d& T_out_camera = Eigen::Isometry3d::Identity());
// Writes to a temporary file and renames it, so a failed export leaves no
// half-written file behind.
size_t writePly(const std::filesystem::path& path, const OrganizedCloud& cloud,
                const cv::Mat& color_bgr,
                const Eigen::Isometry3d& T_out_camera = Eigen::Isometry3d::Identity());

}  // namespace facet
