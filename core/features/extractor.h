// One call for all per-frame features of method.md steps 3-4: planar surface
// segments, their outlines (boundary polygons and a triangulation a renderer
// can draw) and 3-D line segments, with the time each stage took. Reuse one
// extractor across frames: every stage keeps its buffers.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"
#include "core/features/lines.h"
#include "core/features/outline.h"
#include "core/features/planes.h"
#include "core/params.h"
#include "core/point_cloud.h"

namespace facet::features {

struct FeatureExtractorOptions {
  PlaneSegmenterOptions planes;
  OutlineOptions outline;
  LineExtractorOptions lines;
  bool outlines = true;  // boundary polygons + triangulation (for drawing and export)
  bool line_segments = true;
  // 2: the outlines are built on a second thread while the lines are
  // extracted (both only read the planes and the cloud).
  int threads = 1;
};

// The options from the parameter registry's "planes", "lines" and "outline"
// groups (core/params.cpp), so the CLI, the studio and a map share one set.
FeatureExtractorOptions featureOptionsFromParams(const ParamSet& params);

struct FrameFeatures {
  PlaneSegmentation planes;
  std::vector<SegmentOutline> outlines;  // one per segment (empty when disabled)
  LineSet lines;
  double planes_ms = 0, outlines_ms = 0, lines_ms = 0;  // wall time of each stage
};

class FeatureExtractor {
 public:
  FeatureExtractor(const PinholeIntrinsics& K, const FeatureExtractorOptions& options = {});
  // color_bgr: CV_8UC3 registered to depth, or empty. Plane segmentation
  // uses it to tell surfaces apart where depth cannot; colour edges need it.
  void run(const OrganizedCloud& cloud, const cv::Mat& color_bgr, FrameFeatures* out);
  const FeatureExtractorOptions& options() const { return opt_; }

 private:
  FeatureExtractorOptions opt_;
  PlaneSegmenter planes_;
  OutlineBuilder outlines_;
  LineExtractor lines_;
  cv::Mat gray_;
};

}  // namespace facet::features
