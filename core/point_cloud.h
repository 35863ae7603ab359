// Back-projection of a depth image into an organised point cloud in the depth
// camera frame (metres). The per-pixel rays are precomputed once per camera so
// the per-frame loop is one multiply per coordinate and allocation-free.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"

namespace facet {

// Row-major width x height points; invalid pixels hold NaN in all three
// coordinates (so a consumer cannot mistake them for the origin).
struct OrganizedCloud {
  int width = 0;
  int height = 0;
  std::vector<float> xyz_m;  // 3 floats per pixel
  int valid_count = 0;

  const float* at(int u, int v) const { return &xyz_m[3 * (size_t(v) * width + u)]; }
};

class BackProjector {
 public:
  explicit BackProjector(const RgbdCalibration& calib);
  // `depth_raw` must be CV_16UC1 of the calibration's depth size; `out` is
  // resized only when its size differs (reuse it across frames).
  void run(const cv::Mat& depth_raw, OrganizedCloud* out) const;
  const RgbdCalibration& calibration() const { return calib_; }

 private:
  RgbdCalibration calib_;
  std::vector<float> ray_x_;  // (u - cx) / fx per column
  std::vector<float> ray_y_;  // (v - cy) / fy per row
  std::vector<float> metres_per_raw_;  // lookup: raw -> metres (NaN when invalid)
};

}  // namespace facet
