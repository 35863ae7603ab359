// 3-D line segments of one RGB-D frame (method.md step 4).
//
// Three kinds, all in the depth camera frame (x right, y down, z forward, m):
//
//  * Occluding edges (kOccluding). A valid pixel p is an edge pixel when the
//    first valid pixel q along one of its four axis directions is farther by
//    more than the step threshold, i.e. z_q - z_p > max(step_fraction z_p,
//    step_sigmas sigma_z) with sigma_z = z_p z_q sigma_d / (f b), which is
//    step_sigmas times the Kinect sigma_z for small steps (the test is a
//    disparity difference, where the noise is the same at every depth). So
//    the edge lies on the NEAR side, on the occluding object. q may lie
//    beyond up to `max_gap_px` invalid pixels: Kinect projector shadows and
//    edge dropouts sit beside near objects, and the far surface beyond them
//    is what proves the step. A run of invalid pixels with no valid pixel
//    within the gap is not a step by default (`invalid_is_far`): holes in a
//    surface (black or shiny patches) would otherwise ring every hole with
//    false "occluding" edges. Image borders never count. Two vetoes: a step
//    between pixels of the same plane segment is no occlusion (a grazing
//    floor), and a pixel that is itself farther than its inner neighbour by
//    a step is a flying pixel (a mix of both depths): its inner neighbour is
//    the edge instead.
//    Edge pixels are chained into 8-connected contours (greedy, preferring
//    the straightest continuation), each contour is split recursively at its
//    point of largest deviation from the chord (Douglas-Peucker) until every
//    piece is straight within `split_tolerance_px`, and pieces shorter than
//    `min_length_px` are dropped. The 3-D line of a piece: the 2-D line is a
//    total-least-squares fit to the pixels; along it, the inverse depth of a
//    3-D line is an affine function of the image position, and the Kinect
//    measures inverse depth (disparity) with the same Gaussian noise at every
//    depth, so w = 1/z = a + b s is fitted by iteratively reweighted least
//    squares (Tukey weights, scale from the noise model or the residuals,
//    whichever is larger) - flying pixels, which are always too far, drop
//    out. When most near-side pixels carry one plane segment's label and
//    their inverse depths agree with that plane (the medians of both halves
//    within snap_max_residual_sigmas standard errors), the line is snapped
//    onto the plane instead (the pixel rays of the 2-D line intersected with
//    it): the plane is fitted to thousands of points, so this is about three
//    times more accurate than the edge pixels' own depths (measured, median);
//    segment_a then names it. Not where the rays graze the plane (snap_max_incidence_deg),
//    where a tenth of a degree of normal error is centimetres of depth.
//    Edge pixels are pixel centres on the near side, so the 3-D line lies
//    about half a pixel inside the occluder's true outline.
//  * Plane-plane intersections (kIntersection). For every pair of plane
//    segments that touch in the label image (4-neighbours, or across one
//    unlabelled pixel) along at least `min_shared_boundary_px` pixels, with
//    normals more than `min_intersection_angle_deg` apart: the 3-D line is
//    the intersection of the two planes. The boundary points of both sides
//    must lie near it (within intersection_distance_sigmas sigma_z +
//    intersection_distance_px pixels' footprint in 3-D), so a depth step
//    between two planes (a table top in front of the floor) gives no
//    intersection; the boundary must follow the line's image (median pixel
//    distance of each half of a piece within intersection_image_px), so two
//    noisy far patches whose planes happen to cross give none either;
//    and each segment's centroid must be off the other's plane by more than
//    `min_centroid_offset_sigmas` sigma_z (a sliver split off a wall with a
//    wrong normal lies on the wall: no crease).
//    The inliers are projected onto the line; the projections are split
//    where they leave a gap of more than `intersection_gap_px` (a cabinet in
//    front of a wall-floor crease gives two segments), and each piece spans
//    the `extent_percentile` to 1 - `extent_percentile` quantiles.
//  * Colour edges (kColour, off by default): Canny on the grey image where
//    depth is valid and no occluding edge or boundary between two segments
//    is within `colour_suppress_px`, chained and split as above, and lifted
//    onto the plane segment under them (pieces with less than
//    snap_min_fraction of their pixels on one plane are skipped).
//
// Uncertainty. Every line is a function of a few fitted parameters: the 2-D
// line's lateral offset and angle (variances sigma_l^2 / N and sigma_l^2 /
// sum s_i^2, sigma_l the RMS lateral residual, at least 0.3 px; occluding
// edges add outline_sigma_px^2 to the offset's, which no number of pixels
// reduces), the inverse
// depth (a, b) with their least-squares covariance, or a plane's (s1, s2,
// rho) covariance (PlaneSegment::cov_s1_s2_rho times
// plane_covariance_inflation), and the two end positions along the line,
// each uncertain by `endpoint_sigma_px` pixels (where a chain or a shared
// boundary stops is set by corners, dropouts and occlusion, not by noise).
// The endpoint covariances and the direction covariance are propagated
// through those functions by central differences (the functions are smooth
// and cheap; 2 x 8 evaluations per line). Endpoint covariances therefore
// include the along-line uncertainty; the direction covariance does not
// depend on it. Direction perturbations live in the tangent basis of
// directionTangentBasis().
//
// Lines are sorted by 3-D length and the `max_lines` longest are kept.
// Compared with the authors' code (depth discontinuities only, invalid
// neighbours counted as far, single-point endpoint covariances, the 20
// longest kept), this adds creases and colour edges, plane snapping, and
// covariances that shrink with support.
//
// Measured (tests/lines_synth_test.cpp: 39 synthetic 640 x 480 views, full
// Kinect noise, the planes' defaults of 2026-12-24, segmented with the
// colour image as FeatureExtractor does): per frame 18.6 occluding edges (27
// % snapped) and 10.1 intersections; intersection direction error median
// 0.07 deg, p90 1.2 deg, endpoints median 1.2 mm (p90 12 mm) off the true
// crease; occluding endpoints median 0.9 mm (p90 5.1 mm) off the true
// surface, snapped ones 0.4 mm; 99.6 % on the near side. Intersection NEES
// (2 DoF) of the direction mean 2.78, median 0.43, across the line mean
// 2.88, median 0.59: the 82 % of lines whose planes are within their 99 %
// bound have direction mean 0.63 (the factor plane_covariance_inflation
// makes them conservative), the rest 12.7 -- the planes' tail (a wall and a
// bookcase back 2 cm in front of it at 4 m in one segment, strips over a
// step); occluding endpoints' NEES along the surface normal mean 0.82
// unsnapped, 1.35 snapped (1 DoF; 1.53 and 1.75 without outline_sigma_px).
// bench/features_bench.cpp, one thread, shared 2-core
// machine: 2.0-2.2 ms per 7-Scenes frame on a normal day (planes computed
// beforehand; FastLineDetector, 2-D only, takes 2x as long).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"
#include "core/features/depth_noise.h"
#include "core/features/planes.h"
#include "core/point_cloud.h"

namespace facet::features {

struct LineExtractorOptions {
  // Occluding edges: z_q - z_p > max(step_fraction z_p, step_sigmas sigma_z)
  // (see above). 6 sigma of one reading is 4.2 sigma of a neighbour
  // difference: a handful of false pixels per frame, which never chain.
  double step_sigmas = 6.0;
  double step_fraction = 0.03;  // 3 cm at 1 m; grazing surfaces change by ~1 cm / px at 1 m
  int max_gap_px = 24;          // Kinect shadows are f b (1/z_near - 1/z_far) px wide: 20 px for 1 m vs 2 m
  bool invalid_is_far = false;  // true: an invalid run longer than the gap is a step (the authors' choice)
  // Chains and splitting.
  double split_tolerance_px = 2.0;  // Kinect edges wobble by about a pixel
  int min_length_px = 20;           // image length of a kept segment
  double min_length_m = 0.05;       // and its 3-D length
  int max_lines = 50;               // the longest (3-D) are kept
  // Fitting occluding edges.
  double outlier_sigmas = 3.0;            // IRLS: residuals beyond this are outliers
  bool snap_to_plane = true;              // occluding edges onto their near-side plane segment
  double snap_min_fraction = 0.6;         // share of the piece's pixels on that segment
  double snap_max_residual_sigmas = 3.0;  // median inverse-depth residual to the plane, in standard errors
  double snap_max_incidence_deg = 70;     // no snapping (nor colour edges) where rays graze the plane
  double endpoint_sigma_px = 2.0;         // along-line uncertainty of each end
  // Where the true outline lies within the edge pixels: uniform over a pixel
  // (1 / sqrt(12) px), and along a line near an image axis the same offset
  // for every pixel, so this part of the lateral uncertainty does not shrink
  // with the number of pixels (the fit's own part, sigma_l^2 / N, does).
  // Without it the occluding endpoints' NEES along the surface normal was
  // 1.75 snapped / 1.53 unsnapped (1 DoF), from long lines on surfaces seen
  // nearly edge-on, where the lateral position is the error along the normal.
  double outline_sigma_px = 0.29;
  // Plane-plane intersections.
  double min_intersection_angle_deg = 20.0;
  int min_shared_boundary_px = 20;
  // Each segment's centroid must lie farther than this * sigma_z (one
  // reading at its depth) from the other plane: slivers split off a plane
  // with a wrong normal lie on their neighbour and make false creases.
  double min_centroid_offset_sigmas = 1.5;
  double intersection_distance_sigmas = 3.0;  // boundary point to the line: this * sigma_z ...
  double intersection_distance_px = 3.0;      // ... plus this many pixels' footprint (z / f each)
  double intersection_image_px = 3.0;         // median pixel distance of the boundary to the line's image
  double min_inlier_fraction = 0.5;           // of the boundary points, on each side
  double extent_percentile = 0.01;            // the extent is the 1st - 99th percentile
  double intersection_gap_px = 12;            // split where the projections leave this gap
  // Applied to PlaneSegment::cov_s1_s2_rho wherever a line is derived from a
  // plane (snapped edges, intersections, colour edges). 2 was chosen when the
  // segmenter's covariance assumed independent pixels; the recogniser's line
  // terms are tuned with it. With today's plane covariance (inflation 8, the
  // cluster-robust and crease terms) the median NEES of intersection
  // directions is 0.43 (2 DoF ideal 1.39) and of snapped endpoints 0.25 (1 DoF:
  // 0.45) on tests/lines_synth_test.cpp, i.e. conservative; 1 brings them to
  // 0.87 and 0.51, and the synthetic recognition subsets gain 2 queries, but
  // one more 7-Scenes unknown is then accepted (29 of 33, under that bar).
  double plane_covariance_inflation = 2.0;
  // Colour edges.
  bool colour_edges = false;
  double canny_low = 50, canny_high = 150;  // cv::Canny thresholds, 3x3 Sobel
  int colour_suppress_px = 3;               // no colour edge this close to a depth edge or segment boundary
  void Check() const;                       // throws std::invalid_argument
};

enum class LineType : uint8_t { kOccluding, kIntersection, kColour };
const char* toString(LineType type);

struct LineSegment3D {
  Eigen::Vector3d p0_camera_m = Eigen::Vector3d::Zero(), p1_camera_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_camera = Eigen::Vector3d::UnitX();  // unit, p0 -> p1
  double length_m = 0;
  // Endpoint covariances (m^2), including the along-line uncertainty.
  Eigen::Matrix3d cov_p0_m2 = Eigen::Matrix3d::Identity(), cov_p1_m2 = Eigen::Matrix3d::Identity();
  // Direction perturbation (rad^2): d' ~ normalise(d + B delta), delta ~ N(0,
  // cov), B = directionTangentBasis(*this).
  Eigen::Matrix2d cov_direction_rad2 = Eigen::Matrix2d::Identity();
  Eigen::Vector2f p0_px = Eigen::Vector2f::Zero(), p1_px = Eigen::Vector2f::Zero();  // image end points
  int support_px = 0;  // chain pixels, or inlier boundary points of an intersection
  LineType type = LineType::kOccluding;
  // Plane segment indices into PlaneSegmentation::segments: occluding edges
  // snapped onto their near-side plane and colour edges name it in
  // segment_a; intersections name both planes (segment_a < segment_b).
  int segment_a = -1, segment_b = -1;
};

// The 2-D basis of cov_direction_rad2, columns unit and orthogonal to the
// direction d: e1 = normalise(m x d) with m the segment's midpoint (the normal
// of the plane through the camera centre and the line: the image pins this
// component down), e2 = d x e1 (tilting the line in depth). Falls back to any
// orthonormal pair when the line points at the camera centre. Transform it
// with the line when changing frames.
Eigen::Matrix<double, 3, 2> directionTangentBasis(const LineSegment3D& line);

struct LineSet {
  std::vector<LineSegment3D> lines;  // longest first
  // Diagnostics of the last run.
  int edge_pixels = 0;         // occluding edge pixels
  int chains = 0;              // occluding contours
  int boundary_pairs = 0;      // plane pairs sharing enough boundary
  int colour_edge_pixels = 0;  // Canny pixels kept (colour_edges only)
  int candidates = 0;          // lines before the max_lines cut
};

class LineExtractor {
 public:
  LineExtractor(const PinholeIntrinsics& K, const LineExtractorOptions& options = {},
                const DepthNoiseOptions& noise = {});
  // `planes` should be the segmentation of `cloud` (labels of another size
  // are ignored: no snapping, no intersections). `gray` may be empty; when
  // colour_edges is on it must be CV_8UC1 on the depth grid, else it is
  // ignored. A cloud of another size than K's is taken as the same camera at
  // another resolution (K scaled); buffers are re-allocated once. `out` is
  // reused across frames: no per-pixel allocation.
  void run(const OrganizedCloud& cloud, const PlaneSegmentation& planes, const cv::Mat& gray, LineSet* out);

  const LineExtractorOptions& options() const { return opt_; }
  const DepthNoiseModel& noise() const { return noise_; }

 private:
  struct Point2 {   // one chain pixel
    float u, v, w;  // w: inverse depth (1/m)
    int label;      // plane segment of the pixel or of its near side, -1 none
  };
  struct Piece {
    int begin, end;  // [begin, end) into chain_px_
  };
  struct BoundaryPoint {
    int pair;  // index into pairs_
    int code;  // 2 * pixel index + side (0: on segment a, 1: on b)
  };
  struct Pair {
    int a, b;   // segments, a < b
    int count;  // contacts while scanning; then boundary points (two per contact)
    int begin;  // into pair_points_
  };
  struct ImageFit {  // a TLS 2-D line through pts_, s measured from its centroid
    double sigma_l = 0, s_min = 0, s_max = 0, sum_s2 = 0;
    double sigma_systematic_px = 0;  // lateral uncertainty shared by every pixel (not / N)
  };
  // edge_ bytes: the step directions (+u, -u, +v, -v) of an occluding edge
  // pixel, or 1 for a colour edge pixel; and the chaining's visited mark.
  static constexpr uint8_t kDirBits = 0x0F, kVisited = 0x80;
  using Params = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>;
  using ParamCov = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;

  void resize(int width, int height);
  Eigen::Vector3d ray(double u, double v) const;
  Eigen::Vector2d project(const Eigen::Vector3d& p) const;
  // Occluding edges (lines.cpp).
  void findOccludingEdges(const PlaneSegmentation& planes, bool use_labels, LineSet* out);
  void traceChains();
  void follow(int start, int first_dir, std::vector<int>* path);
  void splitChains(int min_px);
  void fitOccluding(const Piece& piece, const PlaneSegmentation& planes, bool use_labels, LineSet* out);
  bool fitImageLine(Eigen::Vector2d* c, Eigen::Vector2d* t, ImageFit* fit) const;
  int majorityLabel(double min_fraction) const;
  bool planeAgrees(const PlaneSegment& plane, double sigmas);
  // Also narrows fit->s_min / s_max to the inliers' extent: past it the
  // depths do not support the line (it bends, or runs onto another surface).
  bool fitInverseDepth(const Eigen::Vector2d& c, const Eigen::Vector2d& t, double sigma_w, double* a,
                       double* b, Eigen::Matrix2d* cov_ab, ImageFit* fit);
  // Lines from planes and the covariance propagation (lines_planes.cpp).
  template <class DepthAt>
  bool finishImageLine(const Eigen::Vector2d& c, const Eigen::Vector2d& t, const ImageFit& fit, Params x0,
                       ParamCov cov, const DepthAt& depthAt, LineSegment3D* line) const;
  bool finishInverseDepth(const Eigen::Vector2d& c, const Eigen::Vector2d& t, const ImageFit& fit, double a,
                          double b, const Eigen::Matrix2d& cov_ab, LineSegment3D* line) const;
  bool finishOnPlane(const Eigen::Vector2d& c, const Eigen::Vector2d& t, const ImageFit& fit,
                     const PlaneSegment& plane, LineSegment3D* line) const;
  void findIntersections(const OrganizedCloud& cloud, const PlaneSegmentation& planes, LineSet* out);
  void intersectPair(const OrganizedCloud& cloud, const PlaneSegmentation& planes, const Pair& pair,
                     LineSet* out);
  bool boundaryFollowsImage(size_t begin, size_t end);
  void addIntersection(const PlaneSegmentation& planes, const Pair& pair, const Eigen::Vector3d& o,
                       const Eigen::Vector3d& d, double t0, double t1, int support, LineSet* out) const;
  void findColourEdges(const cv::Mat& gray, const PlaneSegmentation& planes, bool use_labels, LineSet* out);

  PinholeIntrinsics K_;   // as given
  PinholeIntrinsics Kw_;  // for the current image size
  LineExtractorOptions opt_;
  DepthNoiseModel noise_;
  int width_ = -1, height_ = -1;

  std::vector<float> z_;            // depth per pixel (m), 0 invalid
  std::vector<uint8_t> edge_;       // occluding edge bits (1 << dir) | visited bit; or Canny mask
  std::vector<uint8_t> row_flags_;  // per-row candidates
  std::vector<int> chain_px_;       // all chains' pixel indices, concatenated
  std::vector<int> chain_begin_;
  std::vector<int> fwd_, bwd_;  // tracing scratch
  std::vector<Piece> pieces_;
  std::vector<Piece> stack_;
  std::vector<Point2> pts_;
  std::vector<double> scratch_;  // residuals, projections
  std::vector<int> seg_votes_;
  std::vector<int> pair_index_;  // S x S -> pairs_ or -1
  std::vector<Pair> pairs_;
  std::vector<BoundaryPoint> boundary_;
  std::vector<int> pair_points_;  // boundary point codes grouped by pair
  struct Projection {
    double along_m;   // boundary point projected onto the intersection line
    double image_px;  // its pixel's signed distance to the line's image
  };
  std::vector<Projection> proj_;
  cv::Mat canny_, suppress_, suppress_dilated_;
};

}  // namespace facet::features
