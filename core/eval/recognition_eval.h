// The place-recognition benchmark behind `facet eval recognition`:
//  - 7-Scenes (../shared/data/README.md): a map of the keyframes the system
//    selects from frames 0-499 (0.25 m / 20 deg), queries every 5th frame of
//    500-995; a query is a positive when a keyframe's true pose is within
//    0.5 m and 30 deg (optical axis), and correctly recognised when the top
//    answer names a positive keyframe with a relative pose within 0.2 m and
//    10 deg; the others must be answered "unknown place".
//  - the synthetic building of `facet synth bench`: the map/ recording's
//    places as local models (images of one place fused), the queries of the
//    four subsets (unchanged, dynamic, lighting, both) must name their place
//    within 0.2 m / 10 deg, those of `unknown` must be rejected.
// Every query is localised with the decision threshold at 0, so that the
// whole trade-off (positives correct vs unknowns rejected as
// recognition.min_score sweeps) comes from one run.
#pragma once
#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>
#include "core/recognition/map_builder.h"
#include "core/recognition/recognizer.h"

namespace facet::eval {

struct RecognitionEvalOptions {
  recognition::FrameProcessorOptions processing;
  recognition::RecognizerOptions recognizer;  // min_score is the operating point reported
  recognition::MapBuildOptions map;
  double correct_m = 0.2, correct_deg = 10;    // a correct pose
  double positive_m = 0.5, positive_deg = 30;  // 7-Scenes: a positive query
  int threads = 2;
  // Give the map and every query the true gravity direction (from the
  // ground-truth poses, as an IMU would): 7-Scenes' gravity-direction.txt,
  // the synthetic building's -z.
  bool gravity = false;
  // 7-Scenes: recognise against this map instead of building one from the
  // protocol's keyframes (a map that went through the database, JSON or an
  // operator's edits); null: build it.
  const recognition::Map* map_7scenes = nullptr;
};

struct QueryOutcome {
  std::string subset, name;
  bool positive = false;  // the place is in the map
  // At threshold 0: the answer's model and pose, and whether they are right.
  bool in_place = false;     // the pose passed the place test (else "unknown" at any threshold)
  bool model_ok = false, pose_ok = false;
  double score = 0, posterior = 0;
  double t_err_m = -1, r_err_deg = -1;  // of the answer's pose (-1: no hypothesis)
  int fchi = 0;                          // 1-based rank of the first correct hypothesis, 0: none
  // Positives: the score the nearest right local model gets at the
  // ground-truth pose (explainPose; NaN: not computed). Above `score` while
  // the answer is wrong, the right hypothesis was never generated; below it,
  // the scoring preferred the wrong one.
  double truth_score = std::numeric_limits<double>::quiet_NaN();
  int generated = 0;
  std::string answer;                    // the local model named
  recognition::ProcessingTimes processing;
  recognition::StageTimes localisation;
  // The decision at threshold `min_score`.
  bool acceptedAt(double min_score) const { return in_place && score >= min_score; }
  bool correctAt(double min_score) const {
    return positive ? acceptedAt(min_score) && model_ok && pose_ok : !acceptedAt(min_score);
  }
};

struct TradeoffPoint {
  double min_score = 0;
  double positives_correct = 0, unknowns_rejected = 0;  // fractions
};

struct RecognitionDataset {
  std::string name;  // "7-Scenes redkitchen" / "synthetic"
  std::string source;
  int map_models = 0, map_frames = 0;
  double map_build_s = 0;
  std::vector<std::string> subsets;  // in table order
  std::vector<QueryOutcome> queries;
  std::vector<TradeoffPoint> tradeoff;  // as min_score sweeps
  TradeoffPoint balanced;               // best min(positives correct, unknowns rejected)
};

using EvalProgress = std::function<void(const std::string& stage, size_t done, size_t total)>;

// The 7-Scenes protocol on the sequence folder `dir` (calibration: Facet's
// calibration JSON for the unregistered colour, or empty).
RecognitionDataset evaluateSevenScenes(const std::filesystem::path& dir, const std::filesystem::path& calibration,
                                       const RecognitionEvalOptions& options, const EvalProgress& progress = {});

// The synthetic benchmark written by `facet synth bench` into `dir`.
RecognitionDataset evaluateSynthetic(const std::filesystem::path& dir, const RecognitionEvalOptions& options,
                                     const EvalProgress& progress = {});

// Fills tradeoff and balanced from the queries.
void computeTradeoff(RecognitionDataset* d);

// Rotation angle between two poses (deg) and the distance of their origins (m).
double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace facet::eval
