#include "ui/frame_images.h"

#include <algorithm>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace facet::ui {

namespace {
bool validRaw(uint16_t raw, const RgbdCalibration& calib) {
  return raw != 0 && int(raw) < calib.depth_invalid_at_or_above;
}
}  // namespace

cv::Mat colorizeDepth(const cv::Mat& depth_raw, const RgbdCalibration& calib, const DepthColormap& map) {
  if (depth_raw.empty() || depth_raw.type() != CV_16UC1) return {};
  // One lookup per raw value would be 64k entries; a per-pixel affine map to
  // 0..255 is as cheap and needs no table.
  const double metres_per_raw = 1.0 / calib.depth_units_per_m;
  const double span_m = std::max(1e-3f, map.far_m - map.near_m);
  cv::Mat level(depth_raw.size(), CV_8UC1);
  cv::Mat invalid(depth_raw.size(), CV_8UC1);
  for (int v = 0; v < depth_raw.rows; ++v) {
    const uint16_t* d = depth_raw.ptr<uint16_t>(v);
    uint8_t* l = level.ptr<uint8_t>(v);
    uint8_t* bad = invalid.ptr<uint8_t>(v);
    for (int u = 0; u < depth_raw.cols; ++u) {
      bad[u] = validRaw(d[u], calib) ? 0 : 255;
      const double t = (d[u] * metres_per_raw - map.near_m) / span_m;
      l[u] = uint8_t(std::clamp(t, 0.0, 1.0) * 255.0 + 0.5);
    }
  }
  cv::Mat bgr;
  cv::applyColorMap(level, bgr, cv::COLORMAP_TURBO);
  bgr.setTo(cv::Scalar::all(0), invalid);
  return bgr;
}

float depthAtPixel_m(const cv::Mat& depth_raw, const RgbdCalibration& calib, int u, int v) {
  if (depth_raw.type() != CV_16UC1 || u < 0 || v < 0 || u >= depth_raw.cols || v >= depth_raw.rows)
    return std::numeric_limits<float>::quiet_NaN();
  const uint16_t raw = depth_raw.at<uint16_t>(v, u);
  if (!validRaw(raw, calib)) return std::numeric_limits<float>::quiet_NaN();
  return float(raw / calib.depth_units_per_m);
}

}  // namespace facet::ui
