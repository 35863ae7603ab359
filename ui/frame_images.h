// The pictures of a frame the studio shows, made on the CPU (no GL, no
// ImGui): a colourised depth image, the readout under the mouse, and the
// frame's features (plane segments tinted over the colour image, 3-D line
// segments drawn on it) extracted with the session's parameters.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "core/camera.h"
#include "core/features/extractor.h"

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

class StudioModel;

// The current frame's segments and lines, recomputed when the frame, the
// recording or the parameters (StudioModel::paramsVersion) change. Runs on
// the UI thread: one extraction is ~10-30 ms, like a frame load.
class FeatureOverlay {
 public:
  FeatureOverlay();
  ~FeatureOverlay();
  // True when it recomputed (the image changed).
  bool update(const StudioModel& model);
  // CV_8UC3 BGR on the depth grid; empty without a frame.
  const cv::Mat& image() const { return image_; }
  const features::FrameFeatures& features() const { return feats_; }
  int segmentCount() const { return int(feats_.planes.segments.size()); }
  int lineCount() const { return int(feats_.lines.lines.size()); }
  double extractMs() const { return extract_ms_; }
  // Why there is no overlay ("" when there is one).
  const std::string& error() const { return error_; }
  uint64_t version() const { return version_; }

 private:
  std::unique_ptr<features::FeatureExtractor> extractor_;
  features::FrameFeatures feats_;
  cv::Mat image_;
  double extract_ms_ = 0;
  std::string error_;
  uint64_t frame_seen_ = ~uint64_t(0), params_seen_ = ~uint64_t(0), recording_seen_ = ~uint64_t(0);
  uint64_t version_ = 0;
};

// The colour image with each plane segment tinted in its colour
// (features::segmentColor) and the lines drawn in their type's colour.
cv::Mat tintFeatures(const cv::Mat& color_bgr, const features::FrameFeatures& feats);

}  // namespace facet::ui
