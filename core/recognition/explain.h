// Why recognition answered as it did, for the localisation debugger:
// checking the ranked hypotheses against a ground-truth pose (which are
// correct, the rank of the first correct one, the local model that should
// have won), and scoring one local model under a given pose feature by
// feature, saying for each model surface and line whether a query feature
// matched it and, if not, which of the recogniser's tests stopped it.
//
// The tests and terms are the recogniser's own (scoring.cpp's gates through
// recognizer_internal.h, Recognizer::Impl::evaluate for the one-to-one
// assignment and the score), so an explanation cannot disagree with the
// recogniser about what matches. Neighbouring local models' surfaces
// (recognition.neighbour_radius_m) are not part of an explanation.
#pragma once
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/recognition/hypothesis.h"
#include "core/recognition/local_model.h"
#include "core/recognition/recognizer.h"

namespace facet::recognition {

// The evaluation's criteria (core/eval/recognition_eval.h): a pose is
// correct within correct_m / correct_deg of the truth; a local model is the
// right place when its reference camera lies within positive_m of the
// query's and their optical axes within positive_deg.
struct GroundTruthCriteria {
  double correct_m = 0.2, correct_deg = 10;
  double positive_m = 0.5, positive_deg = 30;
};

struct GroundTruthCheck {
  std::vector<bool> correct;      // per ranked hypothesis
  int fchi = 0;                   // 1-based rank of the first correct hypothesis, 0: none
  std::vector<int> right_models;  // indices into map.models that count as the right place
  // The right model whose camera is nearest the query's (-1: the query is
  // not at any mapped place), and where it ranked (1-based, 0: not ranked).
  int expected_model = -1;
  int expected_rank = 0;
  double expected_distance_m = 0, expected_angle_deg = 0;
  // The best hypothesis's pose error.
  double top_error_m = 0, top_error_deg = 0;
};

// Rotation angle between two poses' orientations (deg).
double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

// Needs map.poses_known (else the map frame is not the ground truth's).
GroundTruthCheck checkGroundTruth(const Map& map, const RecognitionResult& result,
                                  const Eigen::Isometry3d& T_map_query_gt, const GroundTruthCriteria& criteria = {});

// What became of one model feature under the explained pose.
enum class FeatureFate {
  kMatched,        // a query feature matched it in the one-to-one assignment
  kIgnored,        // flagged by the operator: takes no part in recognition
  kNotInView,      // under the pose it lies outside the query's image, behind it or faces away
  kDirection,      // no query feature's normal / direction within the angle gate
  kOffset,         // surfaces: normals agree, but no plane offset within the chi-square gate
  kDirectionMahal, // normals agree roughly, but not within their covariance (chi-square)
  kOverlap,        // on the plane / line, but the extents do not overlap
  kPosition,       // lines: perpendicular position outside the gate
  kLowSimilarity,  // passed the geometric gates, descriptor similarity below eps_s made the LLR <= 0
  kNotPositive,    // passed the gates, but the pair's LLR was <= 0
  kTakenByOther,   // its best query feature matched another model feature better
};
const char* featureFateName(FeatureFate fate);  // short, for tables ("offset gate")

struct FeatureVerdict {
  int model_feature = -1;  // index into the local model's surfaces / lines
  FeatureFate fate = FeatureFate::kDirection;
  // The matched query feature, or the one that got furthest through the
  // tests (-1: none got past the first one).
  int query = -1;
  FeatureMatch terms;  // of that pair, as far as its tests went (direction/position LLR when it passed)
  float similarity = -1;  // surfaces: descriptor h of that pair (-1: no descriptors)
  std::string why;        // one line for the operator
};

struct PoseExplanation {
  int model = -1;  // index into map.models
  Eigen::Isometry3d T_model_query = Eigen::Isometry3d::Identity();
  // The local model scored at this pose exactly as the recogniser scores a
  // hypothesis (lines, free-space test; no refinement).
  Hypothesis scored;
  std::vector<FeatureVerdict> surfaces, lines;
  int matchedSurfaces() const;
  int matchedLines() const;
};

// `query` as FrameProcessor made it (its depth thumbnail gives the view for
// kNotInView; without one nothing counts as out of view). Throws
// std::out_of_range for a model index outside the map.
PoseExplanation explainPose(const Map& map, int model, const LocalModel& query, const Eigen::Isometry3d& T_model_query,
                            const RecognizerOptions& options);

// Descriptor similarity h (descriptors::similarity, as the recogniser
// computes it) of every query surface x model surface, row-major (query
// rows); -1 where either has no histogram (the recogniser then uses 1:
// such a pair is never pruned).
std::vector<float> similarityMatrix(const LocalModel& query, const LocalModel& model);

}  // namespace facet::recognition
