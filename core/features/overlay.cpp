#include "core/features/overlay.h"

#include <cmath>
#include <vector>
#include <opencv2/imgproc.hpp>

namespace facet::features {

cv::Vec3b segmentColor(int index) {
  const double h = std::fmod(index * 137.508, 360.0) / 2.0;  // OpenCV hue is 0-180
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h, 170, 230)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr.at<cv::Vec3b>(0, 0);
}

cv::Scalar lineColor(LineType type) {
  switch (type) {
    case LineType::kOccluding: return {0, 230, 255};
    case LineType::kIntersection: return {40, 40, 255};
    case LineType::kColour: return {255, 230, 0};
  }
  return {255, 255, 255};
}

namespace {

void drawLines(cv::Mat& img, const LineSet& lines) {
  for (const LineSegment3D& l : lines.lines) {
    const cv::Point2f a(l.p0_px.x(), l.p0_px.y()), b(l.p1_px.x(), l.p1_px.y());
    cv::line(img, a, b, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);  // dark halo: visible on any colour
    cv::line(img, a, b, lineColor(l.type), 2, cv::LINE_AA);
    cv::circle(img, a, 3, lineColor(l.type), cv::FILLED, cv::LINE_AA);
    cv::circle(img, b, 3, lineColor(l.type), cv::FILLED, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat drawFeatureOverlay(const cv::Mat& color_bgr, const FrameFeatures& f, const std::string& title) {
  const cv::Mat& labels = f.planes.labels;
  const cv::Size size = labels.empty() ? color_bgr.size() : labels.size();
  cv::Mat left = color_bgr.empty() || color_bgr.size() != size ? cv::Mat(size, CV_8UC3, cv::Scalar::all(0))
                                                               : color_bgr.clone();
  cv::Mat right(size, CV_8UC3, cv::Scalar::all(0));
  // One colour per segment, looked up per pixel (segmentColor converts HSV).
  std::vector<cv::Vec3b> palette(f.planes.segments.size());
  for (size_t k = 0; k < palette.size(); ++k) palette[k] = segmentColor(int(k));
  for (int v = 0; v < labels.rows; ++v) {
    const int32_t* lab = labels.ptr<int32_t>(v);
    cv::Vec3b* out = right.ptr<cv::Vec3b>(v);
    for (int u = 0; u < labels.cols; ++u)
      if (lab[u] >= 0 && size_t(lab[u]) < palette.size()) out[u] = palette[size_t(lab[u])];
  }
  // Boundary polygons: corners on pixel edges (x.5 in image coordinates),
  // drawn with 4 fractional bits so they are not rounded half a pixel off.
  constexpr int kShift = 4;
  for (const SegmentOutline& o : f.outlines) {
    auto poly = [&](const std::vector<Eigen::Vector2f>& ring) {
      std::vector<cv::Point> pts;
      pts.reserve(ring.size());
      for (const Eigen::Vector2f& p : ring)
        pts.emplace_back(int(std::lround(p.x() * (1 << kShift))), int(std::lround(p.y() * (1 << kShift))));
      if (pts.size() >= 2) cv::polylines(right, pts, true, cv::Scalar(20, 20, 20), 1, cv::LINE_AA, kShift);
    };
    poly(o.outer_px);
    for (const auto& h : o.holes_px) poly(h);
  }
  drawLines(left, f.lines);
  drawLines(right, f.lines);
  cv::Mat both;
  cv::hconcat(left, right, both);
  auto text = [&](const std::string& s, cv::Point at, cv::Scalar colour) {
    cv::putText(both, s, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(both, s, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
  };
  int counts[3] = {0, 0, 0};
  for (const LineSegment3D& l : f.lines.lines) ++counts[int(l.type) % 3];
  text(title + ": " + std::to_string(f.planes.segments.size()) + " planes, " + std::to_string(f.lines.lines.size()) +
           " lines",
       {8, 20}, cv::Scalar(255, 255, 255));
  const int y = both.rows - 10;
  text("occluding " + std::to_string(counts[0]), {size.width + 8, y}, lineColor(LineType::kOccluding));
  text("intersection " + std::to_string(counts[1]), {size.width + 140, y}, lineColor(LineType::kIntersection));
  if (counts[2] > 0) text("colour " + std::to_string(counts[2]), {size.width + 290, y}, lineColor(LineType::kColour));
  return both;
}

}  // namespace facet::features
