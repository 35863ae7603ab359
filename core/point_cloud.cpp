#include "core/point_cloud.h"

#include <limits>

#include "core/error.h"

namespace facet {

BackProjector::BackProjector(const RgbdCalibration& calib) : calib_(calib) {
  const PinholeIntrinsics& k = calib.depth;
  ray_x_.resize(k.width);
  ray_y_.resize(k.height);
  for (int u = 0; u < k.width; ++u) ray_x_[u] = float((u - k.cx) / k.fx);
  for (int v = 0; v < k.height; ++v) ray_y_[v] = float((v - k.cy) / k.fy);
  // A 256 KiB table replaces a divide and two compares per pixel.
  metres_per_raw_.resize(65536);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int raw = 0; raw < 65536; ++raw)
    metres_per_raw_[raw] = (raw == 0 || raw >= calib.depth_invalid_at_or_above)
                               ? nan
                               : float(raw / calib.depth_units_per_m);
}

void BackProjector::run(const cv::Mat& depth_raw, OrganizedCloud* out) const {
  const int w = calib_.depth.width, h = calib_.depth.height;
  if (depth_raw.type() != CV_16UC1 || depth_raw.cols != w || depth_raw.rows != h)
    throw InputError("depth image", "is " + std::to_string(depth_raw.cols) + "x" +
                                        std::to_string(depth_raw.rows) +
                                        ", the depth intrinsics say " + std::to_string(w) + "x" +
                                        std::to_string(h));
  out->width = w;
  out->height = h;
  out->xyz_m.resize(size_t(w) * h * 3);
  const float* lut = metres_per_raw_.data();
  const float* rx = ray_x_.data();
  int valid = 0;
  for (int v = 0; v < h; ++v) {
    const uint16_t* d = depth_raw.ptr<uint16_t>(v);
    float* p = out->xyz_m.data() + size_t(v) * w * 3;
    const float ry = ray_y_[v];
    for (int u = 0; u < w; ++u) {
      const float z = lut[d[u]];
      p[3 * u + 0] = rx[u] * z;
      p[3 * u + 1] = ry * z;
      p[3 * u + 2] = z;
      valid += (z == z);  // NaN != NaN
    }
  }
  out->valid_count = valid;
}

}  // namespace facet
