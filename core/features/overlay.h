// A picture of one frame's features for people: the colour image with the 3-D
// line segments drawn on it, beside the plane segments (each its own colour,
// its boundary polygon outlined, the lines on top). Used by `facet features`
// and the studio's 2-D views; OpenCV drawing only, no GL.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "core/features/extractor.h"

namespace facet::features {

// A fixed colour per segment index (golden-angle hues), BGR, so overlays of
// the same segmentation compare across runs and tools.
cv::Vec3b segmentColor(int index);
// BGR per line type: occluding yellow, intersection red, colour cyan.
cv::Scalar lineColor(LineType type);

// color_bgr: CV_8UC3 of the labels' size, or empty (a black panel then).
// Returns (colour | segments), 2 W x H, with `title` and a legend.
cv::Mat drawFeatureOverlay(const cv::Mat& color_bgr, const FrameFeatures& features, const std::string& title);

}  // namespace facet::features
