// From one RGB-D frame to a LocalModel (the image-processing stage of
// recognition), and the fusion of several frames taken from one viewpoint
// into one local model.
#pragma once
#include <memory>
#include <string>
#include <vector>
#include "core/descriptors/describer.h"
#include "core/features/extractor.h"
#include "core/params.h"
#include "core/point_cloud.h"
#include "core/recognition/local_model.h"
#include "core/recording.h"

namespace facet::recognition {

struct FrameProcessorOptions {
  features::FeatureExtractorOptions features;
  descriptors::DescriberOptions describer;
  std::string descriptor = "HSV16S";  // one spec name, or "" / "none": no histograms
  int max_surfaces = 40;              // the most informative are kept
  int max_lines = 30;                 // the longest are kept
  bool depth_thumbnail = true;        // queries need it (free-space test); maps do not store it
  // Maps: each surface's triangulated outline and mean colour, and a JPEG
  // thumbnail of the image (for the GUI and export; ~1 ms per frame more).
  bool map_extras = false;
  int thumbnail_width_px = 160;
};

// The "planes", "lines" and "descriptors" registry groups plus
// recognition.max_surfaces / max_lines (map_extras off: queries).
FrameProcessorOptions frameProcessorOptionsFromParams(const ParamSet& params, const std::string& descriptor);

// Time of each image-processing stage of one frame (ms).
struct ProcessingTimes {
  double back_projection_ms = 0, planes_ms = 0, lines_ms = 0, descriptors_ms = 0, model_ms = 0;
  double total() const { return back_projection_ms + planes_ms + lines_ms + descriptors_ms + model_ms; }
};

// Not thread-safe: one per thread. Buffers are reused across frames.
class FrameProcessor {
 public:
  FrameProcessor(const RgbdCalibration& calib, const FrameProcessorOptions& options);
  // The frame's features as a local model in its own camera frame (T_map_model
  // identity, name = frame name). Colour registration happened in
  // Recording::load() and is not counted here.
  LocalModel process(const Frame& frame, ProcessingTimes* times = nullptr);
  const FrameProcessorOptions& options() const { return opt_; }
  const features::FrameFeatures& lastFeatures() const { return feats_; }

 private:
  FrameProcessorOptions opt_;
  BackProjector back_;
  features::FeatureExtractor extractor_;
  std::unique_ptr<descriptors::SurfaceDescriber> describer_;
  OrganizedCloud cloud_;
  features::FrameFeatures feats_;
  descriptors::FrameDescriptors descs_;
  std::vector<double> extent_;  // per segment: x_min, x_max, y_min, y_max
};

// Builds a local model from extracted features. `descriptors` may be null
// (no histograms); the cloud gives the surfaces' in-plane extents. The
// features' outlines, when built, become the surfaces' outlines; with a
// colour image (CV_8UC3 BGR on the depth grid) each surface gets its mean
// colour.
LocalModel makeLocalModel(const features::FrameFeatures& feats, const descriptors::FrameDescriptors* descriptors,
                          const OrganizedCloud& cloud, int max_surfaces, int max_lines,
                          std::vector<double>* scratch = nullptr, const cv::Mat* color_bgr = nullptr);

// A JPEG of the image, `width_px` wide (empty when the image is empty).
std::vector<uint8_t> makeThumbnailJpeg(const cv::Mat& color_bgr, int width_px);

// The nearest reading of each block_px x block_px block of the cloud.
void makeDepthThumbnail(const OrganizedCloud& cloud, const PinholeIntrinsics& K, int block_px, DepthThumbnail* out);

// Fuses local models of images taken from (about) one viewpoint into the
// frame of the first: parts[k] with pose T_first_part[k]. A surface that
// lies on the plane of an earlier one (normals within 3 sigma + 2 deg,
// offsets within 3 sigma + 2 cm) and touches or overlaps it in the plane
// merges into it: extents united, histograms pooled by pixel count, the
// better-supported plane kept. Lines are united (duplicates within 3 cm and
// 3 deg dropped). The result is re-ranked and cut to the options' sizes.
LocalModel fuseLocalModels(const std::vector<LocalModel>& parts,
                           const std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>& T_first_part,
                           int max_surfaces, int max_lines);

// Moves a surface / line into another frame: T_b_a maps frame-a points to frame b.
ModelSurface transformSurface(const ModelSurface& s, const Eigen::Isometry3d& T_b_a);
ModelLine transformLine(const ModelLine& l, const Eigen::Isometry3d& T_b_a);

}  // namespace facet::recognition
