// Pose hypotheses and what the recogniser returns (method.md steps 7-9).
//
// A hypothesis says "the query shows local model `model`, seen with pose
// T_model_query" (maps query-frame points into the model frame). It keeps
// the correspondences it was generated from and, after evaluation, every
// matched feature with its log-likelihood-ratio terms, so a person (and the
// studio) can see why it won or lost.
#pragma once
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace facet::recognition {

// One matched query feature (surface or line) and its terms, in nats, of
// log p(F_i, F'_j | match) - log p(F_i | unmatched). An unmatched query
// feature contributes 0 (its density is the "unmatched" one).
struct FeatureMatch {
  int query = -1, model = -1;  // indices into the query's / model's surfaces or lines
  // Surfaces: model >= the local model's surface count is a neighbouring
  // local model's surface (recognition.neighbour_radius_m): which one.
  int neighbour_model = -1, neighbour_surface = -1;
  float direction_llr = 0;     // normal (surfaces) or direction (lines) term
  float position_llr = 0;      // offset (surfaces) or perpendicular position (lines) term
  float direction_mahal2 = 0;  // squared Mahalanobis distances of the residuals
  float position_mahal2 = 0;
  float similarity = -1;       // descriptor similarity h (surfaces with descriptors), -1 none
  float descriptor_llr = 0;    // the appearance term of h (recognizer.h)
  float llr() const { return direction_llr + position_llr + descriptor_llr; }
};

struct Hypothesis {
  int model = -1;
  Eigen::Isometry3d T_model_query = Eigen::Isometry3d::Identity();
  // Generation: the two surface correspondences that fixed the orientation
  // and two translational DoF (query surface -> model surface), and how the
  // last DoF was found.
  int seed_query[2] = {-1, -1}, seed_model[2] = {-1, -1};
  int last_dof_votes = 0;  // feature pairs that voted for the accepted value (0: no vote, centred)
  int generated_rank = 0;  // order of generation (0 = first)
  // Evaluation.
  double score = 0;        // sum of the matches' LLRs = log p(Z|H) - log p(Z|nothing matched)
  double posterior = 0;    // P(H|Z), normalised over all representatives of all local models
  // The place test: the pose lies within some local model's place
  // (recognition.place_radius_m + place_slack_m / place_angle_deg); outside, the prior
  // log_prior = -recognition.place_margin_nats enters the posterior.
  bool in_place = true;
  double log_prior = 0;
  bool refined = false;
  std::vector<FeatureMatch> surfaces, lines;
  // Free-space test: model surfaces that the query sees through under this
  // pose (most of their visible samples lie clearly in front of the query's
  // nearest reading there), and what that cost in nats (included in score).
  std::vector<int> contradicted;
  double free_space_llr = 0;
};

struct StageTimes {
  double generation_ms = 0, evaluation_ms = 0, refinement_ms = 0, total_ms = 0;
};

struct RecognitionResult {
  bool known = false;       // false: "unknown place"
  std::string decision;     // why, in words ("score 12.3 below the threshold 20", ...)
  int model = -1;           // the best hypothesis's local model (also when unknown)
  Eigen::Isometry3d T_model_query = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_map_query = Eigen::Isometry3d::Identity();
  double score = 0, posterior = 0;
  std::vector<Hypothesis> ranked;  // representatives, best first (the options' keep_top of them)
  int generated = 0;    // hypotheses generated and scored
  int candidates = 0;   // correspondence pairs that passed the angle test
  int pruned_by_descriptor = 0;
  int absorbed = 0;     // near-duplicates of a better hypothesis
  StageTimes times;
};

}  // namespace facet::recognition
