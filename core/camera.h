// Camera model of an RGB-D sensor: pinhole intrinsics for the depth and the
// colour camera, the rigid transform from the depth to the colour camera, and
// the depth unit. Also the registration of colour onto the depth image.
//
// Conventions: pixel (u, v) has its centre at integer coordinates; a point
// p = (x, y, z) in a camera frame projects to u = fx x / z + cx. Frames are
// right-handed, x right, y down, z forward (the optical axis).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

namespace facet {

struct PinholeIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;  // focal lengths in pixels
  double fy = 525.0;
  double cx = 319.5;  // principal point in pixels
  double cy = 239.5;

  // Throws InputError (naming `source`) when the values cannot describe a camera.
  void check(const std::string& source) const;
  Eigen::Matrix3d K() const;
  bool operator==(const PinholeIntrinsics& o) const;
  bool operator!=(const PinholeIntrinsics& o) const { return !(*this == o); }
  // Same camera for a different image size (both axes scaled).
  PinholeIntrinsics scaled(int new_width, int new_height) const;
};

// The depth cameras agree closely enough that a map built with `a` can
// recognise images of `b` (same size; focal lengths within 1 %, principal
// point within 1 % of the image size). The segments and their noise model
// depend on the camera, so maps refuse images of other cameras.
bool compatibleDepthCameras(const PinholeIntrinsics& a, const PinholeIntrinsics& b);

struct RgbdCalibration {
  PinholeIntrinsics depth;
  PinholeIntrinsics color;
  // Maps points from the depth camera frame into the colour camera frame.
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();
  // Raw depth value per metre: 1000 for millimetres, 5000 for TUM RGB-D.
  double depth_units_per_m = 1000.0;
  // Raw values >= this are invalid as well as 0 (7-Scenes marks holes 65535).
  int depth_invalid_at_or_above = 65535;

  // True when colour pixel (u, v) already shows depth pixel (u, v).
  bool registered() const;
  void check(const std::string& source) const;
};

// Resamples `color_bgr` (CV_8UC3, colour camera image) onto the depth image
// grid: each depth pixel with a valid reading is back-projected, moved into
// the colour camera and projected there; the colour is sampled bilinearly.
// Pixels without valid depth, or that project outside the colour image, are
// black. Returns `color_bgr` itself (no copy) when `calib.registered()`.
// `valid` (optional): CV_8UC1, 255 where a colour was sampled, 0 where the
// output is black for want of one; released (empty: "everywhere") when
// nothing had to be registered.
cv::Mat registerColorToDepth(const cv::Mat& depth_raw, const cv::Mat& color_bgr,
                             const RgbdCalibration& calib, cv::Mat* valid = nullptr);

}  // namespace facet
