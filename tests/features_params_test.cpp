// The parameter registry's feature groups and the option structs' defaults
// agree, so the CLI, the studio and library users get the same extraction.
#include <gtest/gtest.h>

#include "core/features/extractor.h"
#include "core/params.h"

using namespace facet;
using namespace facet::features;

TEST(FeatureParams, RegistryDefaultsEqualTheOptionDefaults) {
  const FeatureExtractorOptions d;
  const FeatureExtractorOptions r = featureOptionsFromParams(ParamSet{});
  EXPECT_EQ(r.planes.cell_size_px, d.planes.cell_size_px);
  EXPECT_EQ(r.planes.min_pixels, d.planes.min_pixels);
  EXPECT_DOUBLE_EQ(r.planes.grow_max_angle_deg, d.planes.grow_max_angle_deg);
  EXPECT_DOUBLE_EQ(r.planes.merge_angle_deg, d.planes.merge_angle_deg);
  EXPECT_DOUBLE_EQ(r.planes.merge_max_chi2_ratio, d.planes.merge_max_chi2_ratio);
  EXPECT_DOUBLE_EQ(r.planes.pixel_distance_sigmas, d.planes.pixel_distance_sigmas);
  EXPECT_DOUBLE_EQ(r.planes.covariance_inflation, d.planes.covariance_inflation);
  EXPECT_DOUBLE_EQ(r.planes.robust_cluster_sigmas, d.planes.robust_cluster_sigmas);
  EXPECT_DOUBLE_EQ(r.planes.robust_min_spread_noise, d.planes.robust_min_spread_noise);
  EXPECT_EQ(r.planes.fine_cell_size_px, d.planes.fine_cell_size_px);
  EXPECT_DOUBLE_EQ(r.planes.split_model_fraction, d.planes.split_model_fraction);
  EXPECT_DOUBLE_EQ(r.planes.see_through_m, d.planes.see_through_m);
  EXPECT_DOUBLE_EQ(r.planes.step_seed_sigmas, d.planes.step_seed_sigmas);
  EXPECT_DOUBLE_EQ(r.planes.step_colour_step, d.planes.step_colour_step);
  EXPECT_EQ(r.planes.step_isolated, d.planes.step_isolated);
  EXPECT_DOUBLE_EQ(r.planes.step_smooth_se_m, d.planes.step_smooth_se_m);
  EXPECT_EQ(r.planes.normalised_assignment, d.planes.normalised_assignment);
  EXPECT_EQ(r.planes.crease_piece_max_px, d.planes.crease_piece_max_px);
  EXPECT_DOUBLE_EQ(r.planes.grow_angle_sigmas, d.planes.grow_angle_sigmas);
  EXPECT_DOUBLE_EQ(r.planes.crease_own_bonus, d.planes.crease_own_bonus);
  EXPECT_DOUBLE_EQ(r.planes.crease_covariance, d.planes.crease_covariance);
  EXPECT_DOUBLE_EQ(r.planes.fine_max_tilt_deg, d.planes.fine_max_tilt_deg);
  EXPECT_EQ(r.planes.residual_min_pixels, d.planes.residual_min_pixels);
  EXPECT_EQ(r.planes.residual_absorb_px, d.planes.residual_absorb_px);
  EXPECT_DOUBLE_EQ(r.planes.residual_step_sigmas, d.planes.residual_step_sigmas);
  EXPECT_DOUBLE_EQ(r.planes.residual_min_width_px, d.planes.residual_min_width_px);
  EXPECT_DOUBLE_EQ(r.planes.noise.disparity_sigma_px, d.planes.noise.disparity_sigma_px);
  EXPECT_EQ(r.outlines, d.outlines);
  EXPECT_DOUBLE_EQ(r.outline.simplify_px, d.outline.simplify_px);
  EXPECT_EQ(r.outline.min_hole_px, d.outline.min_hole_px);
  EXPECT_EQ(r.line_segments, d.line_segments);
  EXPECT_EQ(r.lines.max_lines, d.lines.max_lines);
  EXPECT_EQ(r.lines.min_length_px, d.lines.min_length_px);
  EXPECT_DOUBLE_EQ(r.lines.min_length_m, d.lines.min_length_m);
  EXPECT_DOUBLE_EQ(r.lines.split_tolerance_px, d.lines.split_tolerance_px);
  EXPECT_DOUBLE_EQ(r.lines.min_intersection_angle_deg, d.lines.min_intersection_angle_deg);
  EXPECT_EQ(r.lines.colour_edges, d.lines.colour_edges);
  EXPECT_DOUBLE_EQ(r.lines.outline_sigma_px, d.lines.outline_sigma_px);
  EXPECT_EQ(r.threads, d.threads);
}

TEST(FeatureParams, ValuesReachTheOptions) {
  ParamSet p;
  p.set("planes.min_pixels", 1234);
  p.set("lines.colour_edges", 1);
  p.set("outline.extract_outlines", 0);
  const FeatureExtractorOptions o = featureOptionsFromParams(p);
  EXPECT_EQ(o.planes.min_pixels, 1234);
  EXPECT_TRUE(o.lines.colour_edges);
  EXPECT_FALSE(o.outlines);
  EXPECT_THROW(p.set("lines.max_lines", 0), std::invalid_argument);
}
