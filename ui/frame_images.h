// The pictures of a frame the studio shows, made on the CPU (no GL, no
// ImGui): a colourised depth image and the readout under the mouse.
#pragma once

#include <opencv2/core.hpp>

#include "core/camera.h"

namespace facet::ui {

struct DepthColormap {
  float near_m = 0.5f;  // mapped to the cold end of TURBO
  float far_m = 5.0f;   // mapped to the hot end; farther readings saturate
};

// `depth_raw` CV_16UC1 in the calibration's units -> CV_8UC3 BGR, TURBO on
// metres between near_m and far_m; pixels without a reading are black.
cv::Mat colorizeDepth(const cv::Mat& depth_raw, const RgbdCalibration& calib, const DepthColormap& map = {});

// Depth in metres at pixel (u, v) of `depth_raw`, or NaN when there is no
// reading or (u, v) is outside the image.
float depthAtPixel_m(const cv::Mat& depth_raw, const RgbdCalibration& calib, int u, int v);

}  // namespace facet::ui
