// Place recognition against a map of local models (method.md steps 7-9).
//
// Generation. Query and model surfaces are ranked (rankSurfaces). Pairs of
// non-parallel surfaces of the query's top `seed_surfaces` are matched to
// pairs of each model's top `seed_surfaces` with the same angle between the
// normals (within 3 sigma + a floor) and descriptors similar enough
// (h >= eps_s). Candidates are taken in order of the sum of the four
// surfaces' ranks over the whole map (the most informative first; each
// combination once), each put off by `seed_levels_per_nat` rank levels per
// nat its two correspondences' appearance terms fall short of the best,
// until `max_hypotheses`. Two correspondences fix the
// rotation (weighted Kabsch on the normals and their cross product) and the
// translation across the line of intersection of the two planes; the last
// DoF, along that line, comes from 1-D evidence accumulation: every other
// surface pair whose normals agree under the rotation and that is not
// parallel to the line votes for an offset, every line pair too (each query
// feature's votes sharing one unit of weight), and the densest vote
// (Gaussian kernels of each vote's sigma) wins.
//
// Evaluation (the seed's independent surface model, extended to offsets and
// lines in the same form): for each query feature, the best one-to-one model
// feature under the hypothesis contributes log N(residual; 0, C_query +
// C_model) - log p(unmatched) for its normal (unmatched density 1/(2 pi))
// and its offset at the centroid (unmatched: uniform over offset_range_m),
// gated at chi-square 99 % and by an in-plane overlap test; lines likewise
// for direction and perpendicular position. The score is the sum,
// log p(Z|H) up to a constant, and P(H|Z) = exp(score) prior / sum over all
// hypotheses of all local models (near-duplicates across models absorbed
// into the better one); the prior is exp(-place_margin_nats) for a pose
// outside every local model's place, 1 inside. The best `refine_top` are refined by weighted least
// squares over their matches, re-matched and re-scored.
//
// Decision: "unknown place" when the best score is below min_score (nats),
// or its pose lies outside the place the local model stands for
// (place_radius_m / place_angle_deg from the nearest of its images).
#pragma once
#include <memory>
#include <vector>
#include "core/params.h"
#include "core/recognition/hypothesis.h"
#include "core/recognition/local_model.h"

namespace facet::recognition {

struct RecognizerOptions {
  int seed_surfaces = 16;          // per query and model, the top-ranked seed hypotheses
  double min_pair_angle_deg = 25;  // seed pairs need normals at least this far from parallel
  double pair_angle_floor_deg = 2; // angle test: 3 sigma + this
  double eps_s = 0.29;             // descriptor similarity threshold (0: no pruning)
  // Hypotheses generated over the whole map: this many per local model, at
  // most max_hypotheses (the cost stays bounded as the map grows).
  int hypotheses_per_model = 40;
  int max_hypotheses = 1500;
  // Seed order: a seed pair waits this many rank levels per nat its two
  // correspondences' appearance terms fall short of the best (0: rank only).
  double seed_levels_per_nat = 1;
  double normal_floor_deg = 1.5;   // added to every normal sigma (segmentation differs between views)
  double offset_floor_m = 0.02;    // added to every offset sigma
  double offset_range_m = 2.0;     // an unmatched surface's offset: uniform over this
  double line_range_m = 2.0;       // an unmatched line's position: uniform over this squared
  double overlap_margin_m = 0.15;  // matched surfaces' extents must overlap within this
  bool use_lines = true;
  // Lines' share of the score: an intersection line repeats what its two
  // planes already say, and an occluding edge moves with the view.
  double line_weight = 0.5;
  // Free-space test (needs the query's depth thumbnail): each model surface
  // the query sees through costs this many nats. 0: off.
  double free_space_nats = 10;
  // Appearance term of a matched surface pair with descriptor similarity h:
  // descriptor_weight * clamp(6 (h - 0.42), -2, 3) nats, a piecewise-linear
  // fit of log p(h | same surface) / p(h | another) measured by `facet eval
  // descriptors` (HSV16S; 7-Scenes and synthetic agree within ~1 nat),
// doubled: the fit ignores that a wrong pose's pairs are worse than random.
// Matches are not gated by eps_s (lighting changes lower true pairs' h):
// it prunes seeds and votes only. 0: off.
  double descriptor_weight = 2;
  bool eval_gate = true;
  // The full evaluation also matches the query against the surfaces of
  // local models within this distance (map poses needed): a query at the
  // edge of a place sees what its neighbours saw. 0: off.
  double neighbour_radius_m = 0;
  // With a gravity direction in both the query and a local model, a
  // hypothesis's rotation must map one onto the other within this (deg):
  // seeds whose normals' elevations differ more are skipped before any pose.
  double gravity_tolerance_deg = 5;  // eps_s also gates matches in evaluation (else only seeds and votes)
  int refine_top = 8;
  // Every hypothesis is scored on its surfaces; the best this many are then
  // scored in full (lines, free space) and ranked.
  int full_evaluations = 64;
  int first_pass_surfaces = 24;  // query surfaces (most informative) of the first pass
  int keep_top = 20;               // hypotheses kept in the result
  double duplicate_m = 0.2, duplicate_deg = 10;  // representatives: nearer ones are absorbed
  double min_score = 30;           // unknown place below this (nats)
  double place_radius_m = 0.5;     // 0: off
  double place_angle_deg = 30;     // 0: off
  // The place test allows the pose estimate's own error: a pose estimated
  // this much beyond place_radius_m still counts as inside (about twice the
  // median translation error, 0.5-1 cm).
  double place_slack_m = 0.02;
  // Prior of a pose outside every local model's place (the radius and angle
  // above): exp(-place_margin_nats) against one inside (ranking and
  // posterior; see localize()). 0: the best score wins wherever it is.
  double place_margin_nats = 20;
  void check() const;              // throws std::invalid_argument
};

// The "recognition" registry group.
RecognizerOptions recognizerOptionsFromParams(const ParamSet& params);

class Recognizer {
 public:
  // Keeps a reference to `map` (it must outlive the recogniser); prepares its
  // pair tables once. Throws InputError when the map has no local models.
  Recognizer(const Map& map, const RecognizerOptions& options = {});
  ~Recognizer();
  // Not thread-safe (scratch buffers); one recogniser per thread.
  RecognitionResult localize(const LocalModel& query);
  // Scores local model `model` (an index into the map) seen with the given
  // pose exactly as localize() scores a hypothesis (surfaces, lines, the
  // free-space test; no refinement, posterior 0): what a pose that was not
  // generated, e.g. the ground truth, would have scored (explain.h).
  Hypothesis evaluatePose(const LocalModel& query, int model, const Eigen::Isometry3d& T_model_query);
  const RecognizerOptions& options() const { return opt_; }
  const Map& map() const { return map_; }

 private:
  struct Impl;
  const Map& map_;
  RecognizerOptions opt_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace facet::recognition
