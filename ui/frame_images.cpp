#include "ui/frame_images.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/features/overlay.h"
#include "core/recognition/model_builder.h"
#include "ui/studio_model.h"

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

FeatureOverlay::FeatureOverlay() = default;
FeatureOverlay::~FeatureOverlay() = default;

bool FeatureOverlay::update(const StudioModel& model) {
  if (model.frameVersion() == frame_seen_ && model.paramsVersion() == params_seen_ &&
      model.recordingVersion() == recording_seen_)
    return false;
  const bool new_extractor = !extractor_ || model.paramsVersion() != params_seen_ ||
                             model.recordingVersion() != recording_seen_;
  frame_seen_ = model.frameVersion();
  params_seen_ = model.paramsVersion();
  recording_seen_ = model.recordingVersion();
  ++version_;
  image_.release();
  feats_ = features::FrameFeatures();
  extract_ms_ = 0;
  error_.clear();
  const Frame* f = model.frame();
  if (!f || !model.recording()) {
    error_ = model.hasRecording() ? "the frame could not be read" : "no recording is open";
    return true;
  }
  try {
    if (new_extractor) {
      // The features a local model would get: the builder's options.
      features::FeatureExtractorOptions o =
          recognition::frameProcessorOptionsFromParams(model.params(), "none").features;
      extractor_ = std::make_unique<features::FeatureExtractor>(model.recording()->calibration().depth, o);
    }
    const auto t0 = std::chrono::steady_clock::now();
    extractor_->run(model.cloud(), f->color_registered, &feats_);
    extract_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    image_ = tintFeatures(f->color_registered, feats_);
  } catch (const std::exception& e) {
    extractor_.reset();
    feats_ = features::FrameFeatures();
    error_ = std::string("feature extraction failed: ") + e.what();
  }
  return true;
}

cv::Mat tintFeatures(const cv::Mat& color_bgr, const features::FrameFeatures& feats) {
  const cv::Mat& labels = feats.planes.labels;
  cv::Mat out;
  if (color_bgr.type() == CV_8UC3 && (labels.empty() || color_bgr.size() == labels.size()))
    out = color_bgr.clone();
  else if (!labels.empty())
    out = cv::Mat(labels.size(), CV_8UC3, cv::Scalar(40, 40, 40));
  else
    return {};
  if (!labels.empty() && labels.type() == CV_32SC1) {
    // Unsegmented pixels are dimmed so the segments stand out.
    for (int v = 0; v < out.rows; ++v) {
      const int* l = labels.ptr<int>(v);
      cv::Vec3b* p = out.ptr<cv::Vec3b>(v);
      for (int u = 0; u < out.cols; ++u) {
        if (l[u] < 0) {
          p[u] = cv::Vec3b(uint8_t(p[u][0] * 0.4), uint8_t(p[u][1] * 0.4), uint8_t(p[u][2] * 0.4));
          continue;
        }
        const cv::Vec3b c = features::segmentColor(l[u]);
        for (int k = 0; k < 3; ++k) p[u][k] = uint8_t(0.45f * p[u][k] + 0.55f * c[k]);
      }
    }
  }
  const int thickness = std::max(2, out.cols / 320);
  for (const features::LineSegment3D& line : feats.lines.lines) {
    const cv::Point a(cvRound(line.p0_px.x()), cvRound(line.p0_px.y()));
    const cv::Point b(cvRound(line.p1_px.x()), cvRound(line.p1_px.y()));
    cv::line(out, a, b, cv::Scalar(0, 0, 0), thickness + 2, cv::LINE_AA);
    cv::line(out, a, b, features::lineColor(line.type), thickness, cv::LINE_AA);
  }
  return out;
}

}  // namespace facet::ui
