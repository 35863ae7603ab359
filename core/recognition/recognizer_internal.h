// The recogniser's working data (recognizer.cpp, generation.cpp,
// scoring.cpp): features in the form the inner loops want, pair tables.
#pragma once
#include <Eigen/Geometry>
#include <Eigen/StdVector>
#include <memory>
#include <vector>
#include "core/recognition/recognizer.h"

namespace facet::recognition::detail {

struct PreparedSurface {
  Eigen::Vector3d n, c, ex, ey;  // normal, centroid, S_F's in-plane axes
  double rho = 0;
  Eigen::Matrix3d Rt;            // R_frame_surface^T
  Eigen::Matrix3d cov;           // (s1, s2, rho)
  Eigen::Matrix2d cov_n;         // (s1, s2)
  double var_centroid = 0;       // position variance along n at the centroid
  Eigen::Vector4d ext;           // extent about the centroid along ex, ey
  const descriptors::Histogram* descriptor = nullptr;  // null: none
  const std::vector<Eigen::Vector3f>* samples = nullptr;
  // Position variance along n at point p of this surface's frame.
  double varianceAt(const Eigen::Vector3d& p) const { return planePositionVariance(ex, ey, cov, p); }
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

struct PreparedLine {
  Eigen::Vector3d p0, p1, u, mid;
  double length = 0;
  Eigen::Matrix<double, 3, 2> B;  // orthonormal basis perpendicular to u
  Eigen::Matrix3d cov_mid;        // covariance of the midpoint
  Eigen::Matrix3d cov_dir;        // of the direction (perpendicular part), from the end points
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

struct PreparedModel {
  // The local model's own surfaces [0, own), then its neighbours' (moved into
  // its frame; only the full evaluation matches those).
  std::vector<PreparedSurface, Eigen::aligned_allocator<PreparedSurface>> surfaces;
  size_t own = 0;
  // Per own surface / line: its index in the LocalModel (flagged features,
  // LocalModel::ignored, are left out here).
  std::vector<int> surface_index, line_index;
  std::vector<std::pair<int, int>> neighbour_of;  // per surface beyond own: (local model, its surface)
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // zero: unknown
  // The surfaces' (n, rho) and centroid variance packed for the inner loops.
  struct Plane {
    double nx, ny, nz, rho, var_centroid;
  };
  std::vector<Plane> planes;
  std::vector<PreparedLine, Eigen::aligned_allocator<PreparedLine>> lines;
};

PreparedSurface prepareSurface(const ModelSurface& s);  // points into s (descriptor, samples)
PreparedModel prepareModel(const LocalModel& m);

// A seed pair of one local model's surfaces (a < b in rank order).
struct SeedPair {
  int model;
  int a, b;
  float angle_rad;  // between the normals
  float sigma_rad;  // its standard deviation
};

// Candidate rotations/translations are built here and then scored.
struct Pose {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

// The evaluation's gates for one query/model pair under pose (R, t), in
// the order Recognizer::Impl::evaluate applies them (scoring.cpp), for the
// explanation of a pose (explain.h): which test a pair failed, or its terms.
// The descriptor similarity is not filled in (the caller has the histograms).
enum class PairGate { kPass, kDirection, kOffset, kDirectionMahal, kOverlap, kPosition };
PairGate surfacePairGate(const RecognizerOptions& o, const PreparedSurface& q, const PreparedSurface& m,
                         const Eigen::Matrix3d& R, const Eigen::Vector3d& t, FeatureMatch* fm);
// Lines: kDirection (angle > 10 deg), kOverlap (too little overlap along the
// model line), kDirectionMahal, kPosition (perpendicular position gate).
PairGate linePairGate(const RecognizerOptions& o, const PreparedLine& q, const PreparedLine& m,
                      const Eigen::Matrix3d& R, const Eigen::Vector3d& t, FeatureMatch* fm);
// The appearance term of a surface pair of similarity h (scoring.cpp's formula).
double descriptorLlr(const RecognizerOptions& o, float h);

}  // namespace facet::recognition::detail

namespace facet::recognition {

struct Recognizer::Impl {
  std::vector<detail::PreparedModel> models;
  // Neighbours' surfaces moved into each local model's frame (owned here:
  // the prepared surfaces point into them).
  std::vector<std::unique_ptr<std::vector<ModelSurface>>> neighbour_surfaces;
  void addNeighbours(const Map& map, double radius_m);
  // Seed pairs of every model, grouped by rank sum a + b, each group sorted by angle.
  std::vector<std::vector<detail::SeedPair>> pairs_by_rank;
  // Per local model, T_source_map of each of its images (the place test).
  std::vector<std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>> T_source_map;
  // Scratch per query.
  detail::PreparedModel query;
  const DepthThumbnail* query_depth = nullptr;
  Eigen::Vector3d query_gravity = Eigen::Vector3d::Zero();
  // Descriptor similarity cache: per model, query surface x model surface
  // (NaN: not computed yet).
  std::vector<std::vector<float>> similarity;
  std::vector<int> similarity_touched;
  struct Vote {
    double lambda, sigma2;
    double weight = 1;  // a query feature's votes share one unit
  };
  std::vector<Vote> votes;
  std::vector<float> bins;  // the last DoF's vote accumulator
  struct ModelND {
    int j;
    double nd, rho_minus_t0;
  };
  std::vector<ModelND> model_nd;
  // The poses generated so far, per local model (near-duplicates are skipped).
  std::vector<std::vector<detail::Pose, Eigen::aligned_allocator<detail::Pose>>> poses_of_model;
  std::vector<int> models_with_poses;
  struct Candidate {
    int i, j;
    double llr;
    FeatureMatch m;
  };
  std::vector<Candidate> cands;
  std::vector<uint8_t> used_q, used_m;

  // Makes `query` the current one: prepared, its depth thumbnail and gravity
  // taken, the previous query's similarity cache entries cleared.
  void setQuery(const LocalModel& query) {
    this->query = detail::prepareModel(query);
    query_depth = query.depth.empty() ? nullptr : &query.depth;
    query_gravity = query.gravity;
    for (int m : similarity_touched) similarity[size_t(m)].clear();
    similarity_touched.clear();
  }

  // h of query surface qi and model surface mj (1 when either has no
  // histogram), computed once per query.
  float similarityOf(int model, int qi, int mj);
  // Generation (generation.cpp): fills `out` with unscored hypotheses.
  void generate(const RecognizerOptions& o, std::vector<Hypothesis>* out, RecognitionResult* stats);
  void seedHypotheses(const RecognizerOptions& o, int qi, int qk, const detail::SeedPair& mp, int ja, int jb,
                      std::vector<Hypothesis>* out);
  // generate(): seed combinations put off to a later rank level by their appearance.
  struct DeferredSeed {
    int qi, qk;
    const detail::SeedPair* mp;
    int ja, jb;
  };
  std::vector<std::vector<DeferredSeed>> deferred;
  // Scoring (scoring.cpp).
  // full: lines and the free-space test too (else the surfaces only: the
  // cheap first pass over every hypothesis).
  void evaluate(const RecognizerOptions& o, Hypothesis* h, bool full);
  void refine(const RecognizerOptions& o, Hypothesis* h);
  // The free-space test's penalty (<= 0) and the contradicted model surfaces.
  double freeSpace(const RecognizerOptions& o, const Hypothesis& h, std::vector<int>* contradicted) const;
};

}  // namespace facet::recognition
