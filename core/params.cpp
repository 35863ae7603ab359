#include "core/params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace facet {

std::string ParamSpec::flag() const {
  std::string f = "--" + name.substr(name.find('.') + 1);
  for (char& c : f)
    if (c == '_') c = '-';
  return f;
}

const std::vector<ParamSpec>& paramSpecs() {
  // The one table. Add a parameter here, then read it through ParamSet.
  static const std::vector<ParamSpec> k = {
      {"recording.max_pair_gap_s", 0.02, 0.0, 1.0, false,
       "TUM: colour and depth images are paired when their timestamps differ by at most this"},
      {"render.width_px", 1280, 16, 8192, true, "Rendered image width"},
      {"render.height_px", 800, 16, 8192, true, "Rendered image height"},
      {"render.yaw_deg", 35, -360, 360, false, "View yaw around the camera's up axis"},
      {"render.pitch_deg", 25, -89, 89, false, "View elevation above the camera"},
      {"render.distance_scale", 1.0, 0.05, 20, false, "Multiplies the automatic view distance"},
      {"render.point_size_px", 2, 1, 32, false, "Size of a drawn point"},
      {"render.stride_px", 1, 1, 64, true,
       "Draw every N-th depth pixel in u and v (keep a 3-D view under ~150k points at 30 fps)"},
      {"render.frustum_depth_m", 0.4, 0.01, 10, false, "Length of the drawn camera frustum"},
      {"synth.focal_px", 525, 100, 2000, false, "Synthetic sensor focal length (fx = fy; principal point at the image centre)"},
      {"synth.min_depth_m", 0.5, 0.1, 5, false, "Synthetic depth: nothing nearer is measured"},
      {"synth.max_depth_m", 5.0, 1, 20, false, "Synthetic depth: nothing farther is measured"},
      {"synth.disparity_sigma_px", 0.06, 0, 1, false,
       "Disparity noise; sigma_z = z^2 sigma_d / (f b), 0.06 px gives 1.4 mm at 1 m"},
      {"synth.disparity_step_px", 0.125, 0, 1, false, "Disparity quantisation step (Kinect: 1/8 px; 0 = none)"},
      {"synth.edge_dropout", 0.45, 0, 1, false, "Probability that a pixel on the near side of a depth edge is lost"},
      {"synth.flying_pixel", 0.25, 0, 1, false, "Probability that a kept edge pixel mixes foreground and background depth"},
      {"synth.read_noise", 1.5, 0, 20, false, "Colour read noise, 8-bit units"},
      {"synth.queries_per_place", 1, 1, 100, true, "Queries per place and subset (bench size uses at least 5)"},
      // Feature extraction (core/features/extractor.h maps these onto the
      // option structs; tests/features_params_test.cpp keeps the defaults equal).
      {"extract.threads", 1, 1, 2, true,
       "Threads for one frame's features: 2 builds the outlines beside the line extraction"},
      {"planes.cell_size_px", 16, 4, 128, true, "Plane segmentation cell size (40 x 30 cells on 640 x 480)"},
      {"planes.min_pixels", 500, 3, 1e6, true, "Plane segments with fewer pixels are dropped"},
      {"planes.split_model_fraction", 1.0, 0, 10, false,
       "Region split: cells off the region's plane by their noise + this many sigma (+3 mm) may split off"},
      {"planes.see_through_m", 0.03, 0, 10, false,
       "Coplanar pieces are not merged through a cell this far (+3 std. errors) behind both: a gap; 0 = off"},
      {"planes.fine_cell_size_px", 0, 0, 64, true,
       "Second pass over unclaimed pixels with cells this size (narrow surfaces; 8 finds table aprons, ~1 ms); 0 = off"},
      {"planes.residual_min_pixels", 1500, 0, 1e6, true,
       "Residual pass: pieces of unclaimed pixels of continuous depth this large are searched for planes (table legs, door leaves edge-on); 0 = off"},
      {"planes.residual_absorb_px", 800, 0, 1e6, true,
       "Residual pass: segments under this many pixels offer theirs to it too (a fragment of a narrow surface "
       "joins the rest of it); at most min_pixels = only the segments dropped anyway"},
      {"planes.residual_step_sigmas", 5, 0, 100, false,
       "Residual pass: neighbouring 4 px blocks whose inverse depths bend by more than this many std. errors "
       "are apart (a table's legs 35 mm behind its apron); 0 = off"},
      {"planes.residual_min_width_px", 6, 0, 1000, false,
       "Residual pass: a plane must span this many pixels across (narrower strips are mostly edge pixels, whose "
       "depths mix both sides)"},
      {"planes.fine_max_tilt_deg", 3, 0, 90, false,
       "Fine pass: a region whose normal's standard error exceeds this is no segment (a strip of far wall fits any "
       "tilt); 0 = off"},
      {"planes.step_seed_sigmas", 3, 0, 20, false,
       "Step split: 4 px blocks this many std. errors off a large segment's plane seed a part a step proud of it "
       "(a door frame at 3.5 m); 0 = off"},
      {"planes.step_colour_step", 16, 0, 255, false,
       "Step split: a part's mean colour must differ from its surroundings' by this (8-bit, any channel)"},
      {"planes.step_smooth_se_m", 0.004, 0, 1, false,
       "Step split: blocks whose mean is this uncertain (m) seed and grow parts by their 3 x 3 blocks' mean "
       "(a bookcase back 2 cm from its wall at 4 m); 0 = off"},
      {"planes.step_isolated", 1, 0, 1, false,
       "Step split of parts enclosed by other segments (a bookcase back between its shelves): by offset and colour "
       "against the segment up to 36 px away; 0 = off"},
      {"planes.crease_piece_max_px", 2500, 0, 1e6, true,
       "Segments under this many pixels across a crease (90 % of their pixels within the noise of two larger "
       "neighbouring planes that meet them at an angle, each taking 20 %) are dissolved into those; 0 = off"},
      {"planes.grow_max_angle_deg", 30, 1, 89, false, "Region growing: a cell's normal within this of the region's"},
      {"planes.grow_angle_sigmas", 8, 0, 100, false,
       "Region growing: a cell's normal also within this many of its standard errors (+5 deg) of the region's "
       "(8, the default, stops a door open 20 deg at 3.3 m growing into its wall); 0 = off"},
      {"planes.merge_angle_deg", 5, 0.1, 89, false, "Regions whose normals are within this and whose points fit merge"},
      {"planes.merge_max_chi2_ratio", 4, 0, 1e6, false,
       "Coplanar segments merge only if their joint fit's mean squared residual is at most this times theirs apart "
       "(a table's apron and its leg's face 35 mm behind); 0 = off"},
      {"planes.pixel_distance_sigmas", 3, 0.5, 20, false, "A pixel joins a plane within this many sigma of it"},
      {"planes.normalised_assignment", 0, 0, 1, false,
       "A pixel within several planes' noise joins the nearest in units of each plane's noise (1) or in metres (0, the default)"},
      {"planes.covariance_inflation", 8, 0.01, 1000, false,
       "Multiplies the independent-pixel (s1, s2, rho) covariance (8: calibrated on synthetic ground truth)"},
      {"planes.crease_covariance", 1, 0, 100, false,
       "Adds this times d d^T to a plane's covariance, d = its fit's change without its crease pixels (1 widens the covariance of strips between creases; 0 = off)"},
      {"planes.crease_own_bonus", 0.5, 0, 100, false,
       "At a crease a pixel stays with its cell's region unless the other plane is nearer by this many sigma^2 (0 = the nearest plane; 0.5 keeps narrow strips' pixels out of the wall beside them)"},
      {"planes.robust_cluster_sigmas", 3, 0, 100, false,
       "Final refit: cells whose mean is more than this many standard errors off the plane weigh less; 0 = off"},
      {"planes.robust_min_spread_noise", 3, 0, 1000, false,
       "Final refit: a segment whose spread across (variance, m^2) is under this many times one pixel's depth noise "
       "variance keeps its normal (least squares turns a door leaf's edge 4 cm wide at 3 m across itself); 0 = off"},
      {"planes.disparity_sigma_px", 0.07, 0.001, 2, false,
       "Depth noise model: disparity sigma incl. 1/8 px quantisation (sigma_z = z^2 sigma_d / (f b))"},
      {"outline.extract_outlines", 1, 0, 1, true, "Compute boundary polygons and triangulated outlines of the segments"},
      {"outline.simplify_px", 1.5, 0, 50, false, "Boundary polygon simplification tolerance"},
      {"outline.min_hole_px", 200, 0, 1e6, true, "Holes in a segment smaller than this are filled"},
      {"lines.extract_lines", 1, 0, 1, true, "Extract 3-D line segments"},
      {"lines.max_lines", 50, 1, 10000, true, "Keep the longest (3-D) line segments, at most this many"},
      {"lines.min_length_px", 20, 2, 10000, true, "Shortest line segment kept, in the image"},
      {"lines.min_length_m", 0.05, 0, 10, false, "Shortest line segment kept, in 3-D"},
      {"lines.split_tolerance_px", 2, 0.1, 50, false, "Edge chains are split until straight within this"},
      {"lines.min_intersection_angle_deg", 20, 1, 89, false,
       "Plane-plane intersection lines only between planes at least this far from parallel"},
      {"lines.colour_edges", 0, 0, 1, true, "Also colour (Canny) edges lying on a plane segment"},
      {"lines.outline_sigma_px", 0.29, 0, 5, false,
       "Occluding edges: lateral uncertainty of the true outline within the edge pixels, shared by all of an edge's pixels (not reduced by their number)"},
      {"descriptors.erode_px", 2, 0, 20, true,
       "Colour/texture samples skip this many pixels at a segment's border (registration error, mixed pixels)"},
      {"descriptors.min_support_pixels", 100, 1, 1e6, true,
       "Fewest pixels with colour a segment's histograms are built from (interior ones, or all when too thin); "
       "fewer: no descriptor, which prunes nothing"},
      {"descriptors.exposure_grey", 0, 0, 255, false,
       "Colour descriptors: scale each frame's sampled colours to this mean grey (auto-exposure); 0 = off"},
      {"descriptors.row_step", 2, 1, 16, true,
       "Histograms are built from every row_step-th image row (cost; 1 = every row)"},
      {"descriptors.max_samples", 1024, 64, 1e7, true,
       "At most this many pixels per segment enter its histograms (an even subsample)"},
      // Place recognition (core/recognition/recognizer.h).
      {"recognition.model_surfaces", 40, 2, 1000, true,
       "Planar segments kept per image / local model, the most informative first"},
      {"recognition.model_lines", 30, 0, 1000, true, "3-D line segments kept per image / local model, the longest first"},
      {"recognition.seed_surfaces", 16, 2, 64, true,
       "Hypotheses are seeded from pairs among this many top-ranked surfaces of the query and of each local model"},
      {"recognition.min_pair_angle_deg", 25, 1, 89, false,
       "Seed surface pairs need normals at least this far from parallel"},
      {"recognition.eps_s", 0.29, 0, 1, false,
       "Descriptor similarity threshold: surface pairs with h < eps_s are neither seeds nor matches (0 = off)"},
      {"recognition.hypotheses_per_model", 40, 1, 1e5, true,
       "Hypotheses generated per query: this many per local model of the map, at most max_hypotheses"},
      {"recognition.max_hypotheses", 1500, 1, 1e6, true,
       "Hypotheses generated per query over the whole map at most, the most informative seeds first"},
      {"recognition.seed_levels_per_nat", 1, 0, 10, false,
       "Seed order: a seed pair waits this many rank levels per nat its appearance terms fall short of the best (0 = rank only)"},
      {"recognition.normal_floor_deg", 1.5, 0, 30, false,
       "Added to every normal's sigma when matching (segmentations of two views differ)"},
      {"recognition.offset_floor_m", 0.02, 0, 1, false, "Added to every plane offset's sigma when matching"},
      {"recognition.offset_range_m", 2, 0.01, 100, false,
       "An unmatched surface's offset is uniform over this range (the likelihood ratio's reference)"},
      {"recognition.overlap_margin_m", 0.15, 0, 10, false,
       "Matched surfaces must overlap in their plane within this margin"},
      {"recognition.use_lines", 1, 0, 1, true, "Line segments vote for the last DoF and enter the score"},
      {"recognition.line_weight", 0.5, 0, 10, false,
       "Weight of the line matches' terms in the score (an intersection line repeats its planes)"},
      {"recognition.free_space_nats", 10, 0, 1000, false,
       "Each model surface the query sees through under a hypothesis costs this much score (0 = off)"},
      {"recognition.neighbour_radius_m", 0, 0, 100, false,
       "The full evaluation also matches surfaces of local models within this distance (needs map poses; 0 = off)"},
      {"recognition.gravity_tolerance_deg", 5, 0.1, 180, false,
       "With gravity known in the query and a local model, hypotheses must align the two within this"},
      {"recognition.descriptor_weight", 2, 0, 10, false,
       "Weight of a matched surface pair's appearance term, clamp(6 (h - 0.42), -2, 3) nats (0 = off)"},
      {"recognition.full_evaluations", 64, 1, 1e6, true,
       "Hypotheses scored in full (lines, free space) after every one is scored on its surfaces"},
      {"recognition.refine_top", 8, 0, 1000, true,
       "The best hypotheses are refined by weighted least squares over their matches"},
      {"recognition.min_score", 30, 0, 1e6, false,
       "Unknown place when the best hypothesis explains less than this (nats of log-likelihood ratio)"},
      {"recognition.place_radius_m", 0.5, 0, 100, false,
       "A local model stands for poses within this distance of one of its images (0 = any)"},
      {"recognition.place_angle_deg", 30, 0, 180, false,
       "... and optical axes within this angle of that image's (0 = any)"},
      {"recognition.place_slack_m", 0.02, 0, 1, false,
       "The place test allows the pose estimate's error: a pose this far beyond place_radius_m still counts as inside"},
      {"recognition.place_margin_nats", 20, 0, 1000, false,
       "A pose outside every place must score this much more than the best inside to be the answer (unknown place)"},
  };
  return k;
}

const ParamSpec& paramSpec(const std::string& name) {
  for (const auto& p : paramSpecs())
    if (p.name == name) return p;
  std::string group = name.substr(0, name.find('.')), known;
  for (const auto& p : paramSpecs())
    if (p.group() == group) known += (known.empty() ? "" : ", ") + p.name;
  throw std::invalid_argument("unknown parameter '" + name + "'" +
                              (known.empty() ? std::string(" (see `facet params`)") : "; in " + group + ": " + known));
}

double ParamSet::get(const std::string& name) const {
  auto it = values_.find(name);
  return it != values_.end() ? it->second : paramSpec(name).default_value;
}

void ParamSet::set(const std::string& name, double value) {
  const ParamSpec& p = paramSpec(name);
  auto str = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (!std::isfinite(value) || value < p.min_value || value > p.max_value)
    throw std::invalid_argument(name + " = " + str(value) + " is outside [" + str(p.min_value) + ", " +
                                str(p.max_value) + "]");
  if (p.integer && value != std::floor(value))
    throw std::invalid_argument(name + " = " + str(value) + " must be a whole number");
  if (value == p.default_value) values_.erase(name);
  else values_[name] = value;
}

void ParamSet::setFromString(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("expected name=value, got '" + assignment + "'");
  const std::string name = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw std::invalid_argument(name + ": expected a number, got '" + text + "'");
  set(name, v);
}

}  // namespace facet
