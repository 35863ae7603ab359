#include "core/features/extractor.h"

#include <chrono>
#include <thread>
#include <opencv2/imgproc.hpp>

namespace facet::features {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

FeatureExtractorOptions featureOptionsFromParams(const ParamSet& p) {
  FeatureExtractorOptions o;
  o.planes.cell_size_px = p.getInt("planes.cell_size_px");
  o.planes.min_pixels = p.getInt("planes.min_pixels");
  o.planes.fine_cell_size_px = p.getInt("planes.fine_cell_size_px");
  o.planes.fine_max_tilt_deg = p.get("planes.fine_max_tilt_deg");
  o.planes.residual_min_pixels = p.getInt("planes.residual_min_pixels");
  o.planes.residual_absorb_px = p.getInt("planes.residual_absorb_px");
  o.planes.residual_step_sigmas = p.get("planes.residual_step_sigmas");
  o.planes.residual_min_width_px = p.get("planes.residual_min_width_px");
  o.planes.split_model_fraction = p.get("planes.split_model_fraction");
  o.planes.see_through_m = p.get("planes.see_through_m");
  o.planes.step_seed_sigmas = p.get("planes.step_seed_sigmas");
  o.planes.step_colour_step = p.get("planes.step_colour_step");
  o.planes.step_isolated = p.getInt("planes.step_isolated") != 0;
  o.planes.step_smooth_se_m = p.get("planes.step_smooth_se_m");
  o.planes.crease_piece_max_px = p.getInt("planes.crease_piece_max_px");
  o.planes.grow_max_angle_deg = p.get("planes.grow_max_angle_deg");
  o.planes.grow_angle_sigmas = p.get("planes.grow_angle_sigmas");
  o.planes.merge_angle_deg = p.get("planes.merge_angle_deg");
  o.planes.merge_max_chi2_ratio = p.get("planes.merge_max_chi2_ratio");
  o.planes.pixel_distance_sigmas = p.get("planes.pixel_distance_sigmas");
  o.planes.normalised_assignment = p.getInt("planes.normalised_assignment") != 0;
  o.planes.covariance_inflation = p.get("planes.covariance_inflation");
  o.planes.robust_cluster_sigmas = p.get("planes.robust_cluster_sigmas");
  o.planes.robust_min_spread_noise = p.get("planes.robust_min_spread_noise");
  o.planes.crease_covariance = p.get("planes.crease_covariance");
  o.planes.crease_own_bonus = p.get("planes.crease_own_bonus");
  o.planes.noise.disparity_sigma_px = p.get("planes.disparity_sigma_px");
  o.outlines = p.getInt("outline.extract_outlines") != 0;
  o.outline.simplify_px = p.get("outline.simplify_px");
  o.outline.min_hole_px = p.getInt("outline.min_hole_px");
  o.line_segments = p.getInt("lines.extract_lines") != 0;
  o.lines.max_lines = p.getInt("lines.max_lines");
  o.lines.min_length_px = p.getInt("lines.min_length_px");
  o.lines.min_length_m = p.get("lines.min_length_m");
  o.lines.split_tolerance_px = p.get("lines.split_tolerance_px");
  o.lines.min_intersection_angle_deg = p.get("lines.min_intersection_angle_deg");
  o.lines.colour_edges = p.getInt("lines.colour_edges") != 0;
  o.lines.outline_sigma_px = p.get("lines.outline_sigma_px");
  o.threads = p.getInt("extract.threads");
  o.planes.Check();
  o.outline.Check();
  o.lines.Check();
  return o;
}

FeatureExtractor::FeatureExtractor(const PinholeIntrinsics& K, const FeatureExtractorOptions& options)
    : opt_(options), planes_(K, options.planes), outlines_(K, options.outline),
      lines_(K, options.lines, options.planes.noise) {}

void FeatureExtractor::run(const OrganizedCloud& cloud, const cv::Mat& color_bgr, FrameFeatures* out) {
  auto t0 = std::chrono::steady_clock::now();
  planes_.run(cloud, color_bgr, &out->planes);
  out->planes_ms = msSince(t0);
  auto outlines = [&] {
    const auto t = std::chrono::steady_clock::now();
    if (opt_.outlines)
      outlines_.run(out->planes, &out->outlines);
    else
      out->outlines.clear();
    out->outlines_ms = msSince(t);
  };
  auto lines = [&] {
    const auto t = std::chrono::steady_clock::now();
    if (opt_.line_segments) {
      if (opt_.lines.colour_edges && color_bgr.type() == CV_8UC3)
        cv::cvtColor(color_bgr, gray_, cv::COLOR_BGR2GRAY);
      else
        gray_.release();
      lines_.run(cloud, out->planes, gray_, &out->lines);
    } else {
      out->lines = LineSet{};
    }
    out->lines_ms = msSince(t);
  };
  if (opt_.threads >= 2 && opt_.outlines && opt_.line_segments) {
    std::thread worker(outlines);  // touches only outlines_ and out->outlines*
    lines();
    worker.join();
  } else {
    outlines();
    lines();
  }
}

}  // namespace facet::features
