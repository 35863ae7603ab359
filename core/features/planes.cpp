// PlaneSegmenter: see planes.h for the method. All buffers are members sized
// in resize(); run() allocates only when the image size changes or the number
// of segments exceeds any previous frame's.
#include "core/features/planes.h"

#include "core/features/planes_internal.h"
#include "core/features/simd_clones.h"

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace facet::features {

using internal::kDegToRad;
using internal::momentsToMatrix;

namespace {
// The grow_angle_sigmas test's floor: real sensors' low-frequency warp turns
// cell normals by a few degrees beyond any noise model.
constexpr double kGrowAngleFloorDeg = 5.0;
}  // namespace

void PlaneSegmenterOptions::Check() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("plane segmenter: ") + what);
  };
  need(cell_size_px >= 4 && cell_size_px <= 128, "cell_size_px must be in [4, 128]");
  need(min_cell_valid_fraction > 0 && min_cell_valid_fraction <= 1,
       "min_cell_valid_fraction must be in (0, 1]");
  need(cell_residual_sigmas > 0 && cell_residual_floor_m >= 0, "cell residual bounds must be positive");
  need(grow_max_angle_deg > 0 && grow_max_angle_deg < 90, "grow_max_angle_deg must be in (0, 90)");
  need(grow_angle_sigmas >= 0 && std::isfinite(grow_angle_sigmas), "grow_angle_sigmas must be >= 0");
  need(grow_distance_sigmas > 0 && grow_offset_sigmas > 0, "growing sigmas must be > 0");
  need(offset_mean_sigmas > 0 && offset_model_fraction >= 0, "offset test bounds must be positive");
  need(merge_gap_cells >= 0 && merge_gap_cells <= 8, "merge_gap_cells must be in [0, 8]");
  need(merge_angle_deg > 0 && merge_angle_deg < 90, "merge_angle_deg must be in (0, 90)");
  need(merge_max_chi2_ratio >= 0, "merge_max_chi2_ratio must be >= 0");
  need(pixel_distance_sigmas > 0 && pixel_distance_floor_m >= 0, "pixel distance bounds must be positive");
  need(min_pixels >= 3, "min_pixels must be >= 3");
  need(own_region_bonus >= 0, "own_region_bonus must be >= 0");
  need(split_min_cells >= 0 && split_min_part_cells >= 1 && split_model_fraction >= 0,
       "split_min_cells >= 0, split_min_part_cells >= 1 and split_model_fraction >= 0 needed");
  need(crease_piece_max_px >= 0, "crease_piece_max_px must be >= 0");
  need(crease_piece_explained > 0 && crease_piece_explained <= 1, "crease_piece_explained must be in (0, 1]");
  need(crease_piece_share > 0 && crease_piece_share <= 0.5, "crease_piece_share must be in (0, 0.5]");
  need(fine_cell_size_px == 0 || (fine_cell_size_px >= 2 && fine_cell_size_px <= 64),
       "fine_cell_size_px must be 0 (off) or in [2, 64]");
  need(fine_cell_size_px == 0 || cell_size_px % fine_cell_size_px == 0,
       "fine_cell_size_px must divide cell_size_px");
  need(fine_min_valid_fraction > 0 && fine_min_valid_fraction <= 1, "fine_min_valid_fraction must be in (0, 1]");
  need(residual_min_pixels >= 0, "residual_min_pixels must be >= 0");
  need(residual_absorb_px >= 0, "residual_absorb_px must be >= 0");
  need(residual_step_sigmas >= 0, "residual_step_sigmas must be >= 0");
  need(residual_max_normalised_rms > 0, "residual_max_normalised_rms must be > 0");
  need(residual_min_width_px >= 0, "residual_min_width_px must be >= 0");
  need(robust_min_spread_noise >= 0, "robust_min_spread_noise must be >= 0");
  need(residual_max_planes >= 1 && residual_max_planes <= 16, "residual_max_planes must be in [1, 16]");
  need(fine_max_tilt_deg >= 0 && fine_max_tilt_deg <= 90, "fine_max_tilt_deg must be in [0, 90]");
  need(step_seed_sigmas >= 0 && step_grow_sigmas > 0 && (step_seed_sigmas == 0 || step_grow_sigmas <= step_seed_sigmas) &&
           step_min_segment_px >= 0 && step_max_part_fraction > 0 && step_max_part_fraction <= 1,
       "step_seed_sigmas >= 0, 0 < step_grow_sigmas <= step_seed_sigmas, step_min_segment_px >= 0 and "
       "step_max_part_fraction in (0, 1] needed");
  need(covariance_inflation > 0 && merge_covariance_inflation > 0, "covariance inflations must be > 0");
  need(min_covariance_clusters >= 2, "min_covariance_clusters must be >= 2");
  need(crease_covariance >= 0 && std::isfinite(crease_covariance), "crease_covariance must be >= 0");
  need(crease_own_bonus >= 0 && std::isfinite(crease_own_bonus), "crease_own_bonus must be >= 0");
  need(robust_cluster_sigmas >= 0, "robust_cluster_sigmas must be >= 0");
  need(step_smooth_se_m >= 0 && std::isfinite(step_smooth_se_m), "step_smooth_se_m must be >= 0");
  noise.Check();
}

PlaneSegmenter::PlaneSegmenter(const PinholeIntrinsics& K, const PlaneSegmenterOptions& options)
    : K_(K), opt_(options), noise_(K, options.noise) {
  opt_.Check();
  ray_noise2_ = opt_.ray_noise_correction ? noise_.sigmaZ(1.0) * noise_.sigmaZ(1.0) : 0.0;
  resize(K.width, K.height);
}

void PlaneSegmenter::resize(int width, int height) {
  width_ = std::max(width, 0), height_ = std::max(height, 0);
  coarse_.resize(width_, height_, opt_.cell_size_px);
  fine_.resize(width_, height_, opt_.fine_cell_size_px);
  fine_candidates_.assign(fine_.sums.size() * 10, 0);
  coarse_fine_segments_.assign(coarse_.sums.size() * 4, 0);
  // Regions and segments: at most one per cell of either grid.
  const size_t cells = coarse_.sums.size() + fine_.sums.size();
  cell_order_.clear(), cell_order_.reserve(cells);
  queue_.clear(), queue_.reserve(cells);
  region_sums_.clear(), region_sums_.reserve(cells);
  region_fit_.clear(), region_fit_.reserve(cells);
  region_parent_.clear(), region_parent_.reserve(cells);
  region_cells_.clear(), region_cells_.reserve(cells);
  region_segment_.clear(), region_segment_.reserve(cells);
  cell_candidates_.assign(coarse_.sums.size() * 10, -1);
  cell_interior_.assign(coarse_.sums.size(), 0);
  cell_aux_.assign(coarse_.sums.size(), Sums{});
  cell_inliers_.assign(coarse_.sums.size(), Sums{});
  cell_used_.assign(coarse_.sums.size(), 0);
  seg_origin_.reserve(cells), seg_weighted_.reserve(cells), seg_fit_.reserve(cells),
      seg_remap_.reserve(cells);
  pixel_planes_.reserve(cells);
  cell_parts_.reserve(coarse_.sums.size() * 2);
  clusters_.reserve(coarse_.sums.size() * 3);
}

PlaneSegmenter::Fit PlaneSegmenter::fitPlane(const Sums& s, bool accurate, double ray_noise_coeff2) {
  Fit f;
  if (s.n < 3) return f;
  const Eigen::Vector3d mean(s.s[0] / s.n, s.s[1] / s.n, s.s[2] / s.n);
  const Eigen::Matrix3d S2 = momentsToMatrix(s.ss) / s.n;
  const Eigen::Matrix3d C_raw = S2 - mean * mean.transpose();
  // Depth noise moves each point along its ray, adding sigma_z^2 r r^T =
  // c^2 z^2 p p^T to the scatter. Plain PCA then tilts the normal towards the
  // rays by ~ sigma_z^2 / lambda_mid -- tens of degrees for a 16 px cell at
  // 3.5 m, which is why far cells' own normals are useless. Subtracting the
  // expected noise scatter (with z at the centroid) removes that bias.
  // The noise can at most be half the measured spread: a noise model that
  // claims more (a wrong camera, far beyond the sensor's range) is not trusted.
  const Eigen::Matrix3d N = (ray_noise_coeff2 * mean.z() * mean.z()) * S2;
  const double t = N.trace() > 0 ? std::min(1.0, 0.5 * C_raw.trace() / N.trace()) : 0.0;
  const Eigen::Matrix3d C = C_raw - t * N;
  if (!C.allFinite()) return f;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  // The closed form is ~10x faster and good enough for 256-point cells; the
  // iterative solver keeps the full precision for the final segment fit.
  if (accurate)
    es.compute(C);
  else
    es.computeDirect(C);
  if (es.info() != Eigen::Success) return f;
  f.n = es.eigenvectors().col(0);
  if (f.n.dot(mean) > 0) f.n = -f.n;  // face the camera
  f.centroid = mean;
  f.rho = f.n.dot(mean);
  f.rms = std::sqrt(std::max(f.n.dot(C_raw * f.n), 0.0));  // the measured spread, noise included
  f.lambda_mid = std::max(es.eigenvalues()(1), 0.0);
  f.major = es.eigenvectors().col(2);
  f.ok = f.n.allFinite() && f.lambda_mid > 0;
  return f;
}

double PlaneSegmenter::rmsToPlane(const Sums& s, const Eigen::Vector3d& n, double rho) {
  if (s.n <= 0) return 0;
  // mean of (n.p - rho)^2 = (n^T S2 n - 2 rho n.S1 + N rho^2) / N
  const Eigen::Vector3d s1(s.s[0], s.s[1], s.s[2]);
  const double msd = (n.dot(momentsToMatrix(s.ss) * n) - 2 * rho * n.dot(s1)) / s.n + rho * rho;
  return std::sqrt(std::max(msd, 0.0));
}

double PlaneSegmenter::offsetTolerance(const Fit& region, double region_points, const Eigen::Vector3d& centroid,
                                       double points, double model_fraction) const {
  // The set's mean distance from the region plane has two random parts: the
  // mean of `points` noisy readings, and the region plane's own error where
  // it is evaluated -- an offset error plus a tilt error growing with the
  // in-plane distance from the region's centroid (its variance ~ sigma^2 /
  // (N lambda_mid) per m^2: the fit of one 16 px cell at 3.5 m is poor 10 cm
  // away). Points' errors are treated as independent; the systematic part
  // (real sensors' low-frequency depth distortion) is a fraction of sigma.
  const double sigma = sigmaAlong(centroid, region.n);
  const double sigma_r = sigmaAlong(region.centroid, region.n);
  const Eigen::Vector3d d = centroid - region.centroid;
  const double d_in2 = std::max((d - region.n * region.n.dot(d)).squaredNorm(), 0.0);
  const double var_mean = sigma * sigma / std::max(points, 1.0);
  const double var_plane = sigma_r * sigma_r / std::max(region_points, 1.0) *
                           (1 + d_in2 / std::max(region.lambda_mid, 1e-8));
  // A small or elongated region's plane is poorly determined across its
  // short axis, and PCA on ray-directed noise tilts it by ~ sigma^2 /
  // lambda_mid (ray_noise_correction removes most, not all, of that): allow
  // that tilt times the in-plane distance. Measured on 7-Scenes, dropping it
  // splits more real surfaces (25 vs 21 in 10 frames) for no synthetic gain.
  const double tilt_bias = sigma_r * sigma_r / std::max(region.lambda_mid, 1e-8);
  const double stat = opt_.offset_mean_sigmas * std::sqrt(var_mean + var_plane) + model_fraction * sigma +
                      tilt_bias * std::sqrt(d_in2);
  return std::min(stat + opt_.offset_floor_m, opt_.grow_offset_sigmas * sigma + opt_.cell_residual_floor_m);
}

double PlaneSegmenter::sigmaAlong(const Eigen::Vector3d& p, const Eigen::Vector3d& n) const {
  return std::sqrt(noise_.varianceAlong(p, n));
}

int PlaneSegmenter::findRoot(int r) {
  while (region_parent_[size_t(r)] != r) {
    region_parent_[size_t(r)] = region_parent_[size_t(region_parent_[size_t(r)])];  // path halving
    r = region_parent_[size_t(r)];
  }
  return r;
}

Eigen::Vector4d PlaneSegmenter::cellColour(int cell) const {
  if (!have_colour_) return Eigen::Vector4d::Zero();
  const cv::Vec3b& c = cell_colour_.at<cv::Vec3b>(cell / coarse_.nx, cell % coarse_.nx);
  return Eigen::Vector4d(c[0], c[1], c[2], 1);
}

double PlaneSegmenter::modelFraction(const Eigen::Vector4d& a, const Eigen::Vector4d& b,
                                     const Eigen::Vector4d& region) const {
  // Colour sums (B, G, R, count). A step between the two neighbours, or a
  // larger one from the region's mean colour (a patchwork picture entered
  // through its frame), marks a likely surface boundary.
  if (!have_colour_ || a(3) <= 0 || b(3) <= 0) return opt_.offset_model_fraction;
  const Eigen::Vector3d ma = a.head<3>() / a(3), mb = b.head<3>() / b(3);
  bool edge = (ma - mb).cwiseAbs().maxCoeff() > opt_.colour_step;
  if (region(3) > 0) edge = edge || (mb - region.head<3>() / region(3)).cwiseAbs().maxCoeff() > 2 * opt_.colour_step;
  return edge ? opt_.offset_model_fraction_colour_edge : opt_.offset_model_fraction;
}

void PlaneSegmenter::computeCellColours(const cv::Mat& color_bgr) {
  have_colour_ = false;
  if (opt_.colour_step <= 0 || color_bgr.empty() || color_bgr.type() != CV_8UC3 || color_bgr.cols != width_ ||
      color_bgr.rows != height_)
    return;
  // Block means of the cells (INTER_AREA over an exact multiple is the mean).
  const int C = opt_.cell_size_px;
  cv::resize(color_bgr(cv::Rect(0, 0, coarse_.nx * C, coarse_.ny * C)), cell_colour_, cv::Size(coarse_.nx, coarse_.ny), 0, 0,
             cv::INTER_AREA);
  have_colour_ = true;
}

// Each cell's moments are summed in 4 lanes (vectors of 4 doubles, kept in
// registers): the pixel loop then has no branch and no dependency from one
// pixel to the next (the scalar sums were 17 % of the segmenter's
// instructions).
FACET_SIMD_CLONES void PlaneSegmenter::computeCells(const OrganizedCloud& cloud) {
  typedef double V4 __attribute__((vector_size(32)));  // GCC / Clang vector extension
  const int C = opt_.cell_size_px;
  const double min_valid = opt_.min_cell_valid_fraction * C * C;
  const V4 zero = {0, 0, 0, 0}, one = {1, 1, 1, 1};
  for (int cy = 0; cy < coarse_.ny; ++cy)
    for (int cx = 0; cx < coarse_.nx; ++cx) {
      V4 m[10] = {zero, zero, zero, zero, zero, zero, zero, zero, zero, zero};  // n, x y z, xx xy xz yy yz zz
      const size_t c = size_t(cy) * coarse_.nx + cx;
      Sums& s = coarse_.sums[c];
      s = Sums{};  // the pixels past a row's last multiple of 4; the lanes are added at the end
      for (int v = cy * C; v < (cy + 1) * C; ++v) {
        const float* p = cloud.at(cx * C, v);
        int i = 0;
        for (; i + 4 <= C; i += 4) {
          const float* q = p + 3 * i;
          const V4 z = {q[2], q[5], q[8], q[11]};
          const auto ok = z == z;  // NaN marks invalid
          const V4 x = ok ? V4{q[0], q[3], q[6], q[9]} : zero;
          const V4 y = ok ? V4{q[1], q[4], q[7], q[10]} : zero;
          const V4 zv = ok ? z : zero;
          m[0] += ok ? one : zero, m[1] += x, m[2] += y, m[3] += zv;
          m[4] += x * x, m[5] += x * y, m[6] += x * zv, m[7] += y * y, m[8] += y * zv, m[9] += zv * zv;
        }
        for (; i < C; ++i)
          if (p[3 * i + 2] == p[3 * i + 2]) s.add(p + 3 * i);
      }
      auto sum = [](const V4& a) { return (a[0] + a[1]) + (a[2] + a[3]); };
      s.n += sum(m[0]);
      for (int k = 0; k < 3; ++k) s.s[k] += sum(m[1 + k]);
      for (int k = 0; k < 6; ++k) s.ss[k] += sum(m[4 + k]);
      coarse_.region[c] = -1;
      coarse_.planar[c] = 0;
      if (s.n >= min_valid) fitCell(coarse_, c);
    }
}

void PlaneSegmenter::fitCell(CellGrid& g, size_t c) {
  const Fit f = fitPlane(g.sums[c], false, ray_noise2_);
  g.fit[c] = f;
  // Planar when the spread along the normal is what the sensor noise at
  // this depth and incidence explains.
  g.planar[c] = f.ok && f.rms <= opt_.cell_residual_sigmas * sigmaAlong(f.centroid, f.n) + opt_.cell_residual_floor_m;
}

PlaneSegmenter::PixelPlane PlaneSegmenter::pixelPlane(const Fit& fit) const {
  // var along n at p = z^2 (a (n.p)^2 + b): DepthNoiseModel::varianceAlong in closed form.
  const double c = noise_.sigmaZ(1.0);
  const double lu = noise_.options().pixel_sigma_px / K_.fx, lv = noise_.options().pixel_sigma_px / K_.fy;
  const Eigen::Vector3d& n = fit.n;
  return {n.x(), n.y(), n.z(), fit.rho, c * c, lu * lu * n.x() * n.x() + lv * lv * n.y() * n.y()};
}

void PlaneSegmenter::CandidateSums::reset(int n) {
  for (int i = 0; i < n; ++i) sums[i] = crease[i] = Sums{}, u0[i] = v0[i] = INT32_MAX, u1[i] = v1[i] = -1;
}

void PlaneSegmenter::flushCandidates(const CandidateSums& acc, const int* cand, int cell) {
  for (int i = 0; i < cand[0]; ++i) {
    if (acc.crease[i].n > 0) {
      const Sums& in = acc.crease[i];
      const double w = weightAt(in, cand[1 + i]);  // as addWeighted() weighs the segment's sums
      Weighted& a = seg_weighted_[size_t(cand[1 + i])];
      a.crease_w += w * in.n;
      for (int k = 0; k < 3; ++k) a.crease_wp[k] += w * in.s[k];
      for (int k = 0; k < 6; ++k) a.crease_wpp[k] += w * in.ss[k];
    }
    if (acc.sums[i].n <= 0) continue;
    addWeighted(acc.sums[i], cand[1 + i]);
    cell_parts_.push_back({cand[1 + i], acc.sums[i], cell});
    Weighted& a = seg_weighted_[size_t(cand[1 + i])];
    a.u0 = std::min(a.u0, acc.u0[i]), a.u1 = std::max(a.u1, acc.u1[i]);
    a.v0 = std::min(a.v0, acc.v0[i]), a.v1 = std::max(a.v1, acc.v1[i]);
  }
}

void PlaneSegmenter::growRegions(CellGrid& g) {
  cell_order_.clear();
  for (size_t c = 0; c < g.planar.size(); ++c)
    if (g.planar[c]) cell_order_.push_back(int(c));
  // Most planar (relative to its noise) first, so seeds sit inside surfaces.
  std::sort(cell_order_.begin(), cell_order_.end(), [&g](int a, int b) {
    return g.fit[size_t(a)].rms < g.fit[size_t(b)].rms || (g.fit[size_t(a)].rms == g.fit[size_t(b)].rms && a < b);
  });
  // Colour belongs to the coarse grid only.
  const bool colour = &g == &coarse_;
  auto colourOf = [&](int c) { return colour ? cellColour(c) : Eigen::Vector4d::Zero().eval(); };
  const double cos_max = std::cos((colour ? opt_.grow_max_angle_deg : 89.0) * kDegToRad);
  for (int seed : cell_order_) {
    if (g.region[size_t(seed)] >= 0) continue;
    const int r = int(region_sums_.size());
    region_sums_.push_back(g.sums[size_t(seed)]);
    region_colour_.push_back(colourOf(seed));
    region_fit_.push_back(g.fit[size_t(seed)]);
    region_parent_.push_back(r);
    region_cells_.push_back(1);
    g.region[size_t(seed)] = r;
    queue_.clear();
    queue_.push_back(seed);
    for (size_t qi = 0; qi < queue_.size(); ++qi) {
      const int c = queue_[qi];
      const int cx = c % g.nx, cy = c / g.nx;
      const int nbs[4][2] = {{cx - 1, cy}, {cx + 1, cy}, {cx, cy - 1}, {cx, cy + 1}};
      for (const auto& nb : nbs) {
        if (nb[0] < 0 || nb[1] < 0 || nb[0] >= g.nx || nb[1] >= g.ny) continue;
        const size_t k = size_t(nb[1]) * g.nx + nb[0];
        if (!g.planar[k] || g.region[k] >= 0) continue;
        const Fit& fc = g.fit[k];
        const Fit& fr = region_fit_[size_t(r)];
        if (fr.n.dot(fc.n) < cos_max) continue;
        const double sigma = sigmaAlong(fc.centroid, fr.n);
        if (opt_.grow_angle_sigmas > 0 && colour) {
          // The cell normal's standard error about its narrower in-plane axis.
          const double tilt_rad = normalStdErrRad(sigma, g.sums[k].n, fc);
          const double max_rad = std::min(opt_.grow_angle_sigmas * tilt_rad + kGrowAngleFloorDeg * kDegToRad,
                                          opt_.grow_max_angle_deg * kDegToRad);
          if (fr.n.dot(fc.n) < std::cos(max_rad)) continue;
        }
        if (rmsToPlane(g.sums[k], fr.n, fr.rho) > opt_.grow_distance_sigmas * sigma + opt_.cell_residual_floor_m)
          continue;
        // The RMS test alone lets a parallel step of ~2 sigma pass (a picture
        // 3 cm proud of a wall at 3.5 m); the cell's mean is much better
        // determined than one point, so it is tested against its own error.
        if (std::abs(fr.n.dot(fc.centroid) - fr.rho) >
            offsetTolerance(fr, region_sums_[size_t(r)].n, fc.centroid, g.sums[k].n,
                            modelFraction(colourOf(c), colourOf(int(k)), region_colour_[size_t(r)])))
          continue;
        g.region[k] = r;
        region_sums_[size_t(r)].add(g.sums[k]);
        region_colour_[size_t(r)] += colourOf(int(k));
        ++region_cells_[size_t(r)];
        const Fit nf = fitPlane(region_sums_[size_t(r)], false, ray_noise2_);
        if (nf.ok) region_fit_[size_t(r)] = nf;
        queue_.push_back(int(k));
      }
    }
  }
}

bool PlaneSegmenter::seeThrough(size_t cell, const Eigen::Vector3d& n_a, double rho_a, const Eigen::Vector3d& n_b,
                                double rho_b) const {
  if (opt_.see_through_m <= 0 || cell >= coarse_.sums.size()) return false;
  const Sums& s = coarse_.sums[cell];
  if (s.n < 1) return false;  // no depth: nothing seen through
  const Eigen::Vector3d p(s.s[0] / s.n, s.s[1] / s.n, s.s[2] / s.n);
  // The normals face the camera, so behind the plane is n . p - rho < 0;
  // the cell's mean is known to sigma / sqrt(n).
  auto behind = [&](const Eigen::Vector3d& n, double rho) {
    return n.dot(p) - rho < -(opt_.see_through_m + 3 * sigmaAlong(p, n) / std::sqrt(s.n));
  };
  return behind(n_a, rho_a) && behind(n_b, rho_b);
}

void PlaneSegmenter::mergeRegions(const CellGrid& grid, int gap_cells) {
  const double cos_merge = std::cos(opt_.merge_angle_deg * kDegToRad);
  auto compatible = [&](int a, int b, double fraction) {
    if (!split_pairs_.empty() && wereSplit(a, b)) return false;
    const Fit& fa = region_fit_[size_t(a)];
    const Fit& fb = region_fit_[size_t(b)];
    if (fa.n.dot(fb.n) < cos_merge) return false;
    // Each region's points against the other's plane, as in growing.
    const double ta = opt_.grow_distance_sigmas * sigmaAlong(fb.centroid, fa.n) + opt_.cell_residual_floor_m;
    const double tb = opt_.grow_distance_sigmas * sigmaAlong(fa.centroid, fb.n) + opt_.cell_residual_floor_m;
    if (rmsToPlane(region_sums_[size_t(b)], fa.n, fa.rho) > ta ||
        rmsToPlane(region_sums_[size_t(a)], fb.n, fb.rho) > tb)
      return false;
    const double oa = offsetTolerance(fa, region_sums_[size_t(a)].n, fb.centroid, region_sums_[size_t(b)].n, fraction);
    const double ob = offsetTolerance(fb, region_sums_[size_t(b)].n, fa.centroid, region_sums_[size_t(a)].n, fraction);
    return std::abs(fa.n.dot(fb.centroid) - fa.rho) <= oa && std::abs(fb.n.dot(fa.centroid) - fb.rho) <= ob;
  };
  for (int cy = 0; cy < grid.ny; ++cy)
    for (int cx = 0; cx < grid.nx; ++cx) {
      const size_t c = size_t(cy) * grid.nx + cx;
      if (grid.region[c] < 0) continue;
      // Forward half of the (2 g + 1)^2 window: the neighbours, and across
      // gaps of merge_gap_cells cells (shelf boards in front of a back panel, a
      // table leg in front of a wall).
      const int g = gap_cells + 1;
      for (int dy = 0; dy <= g; ++dy)
        for (int dx = -g; dx <= g; ++dx) {
          if (dy == 0 && dx <= 0) continue;
          const int nx = cx + dx, ny = cy + dy;
          if (nx < 0 || nx >= grid.nx || ny >= grid.ny) continue;
          const size_t k = size_t(ny) * grid.nx + nx;
          if (grid.region[k] < 0) continue;
          const int a = findRoot(grid.region[c]), b = findRoot(grid.region[k]);
          if (a == b) continue;
          // Across a gap, not through a see-through cell (the one between).
          if (&grid == &coarse_ && (std::abs(dx) > 1 || dy > 1)) {
            const size_t m = size_t(cy + dy / 2) * grid.nx + size_t(cx + dx / 2);
            const Fit &fa = region_fit_[size_t(a)], &fb = region_fit_[size_t(b)];
            if (m != c && m != k && seeThrough(m, fa.n, fa.rho, fb.n, fb.rho)) continue;
          }
          if (!compatible(a, b,
                                    modelFraction(region_colour_[size_t(a)], region_colour_[size_t(b)],
                                                  region_colour_[size_t(a)])))
            continue;
          const int keep = std::min(a, b), gone = std::max(a, b);
          region_parent_[size_t(gone)] = keep;
          region_sums_[size_t(keep)].add(region_sums_[size_t(gone)]);
          region_colour_[size_t(keep)] += region_colour_[size_t(gone)];
          region_cells_[size_t(keep)] += region_cells_[size_t(gone)];
          const Fit nf = fitPlane(region_sums_[size_t(keep)], false, ray_noise2_);
          if (nf.ok) region_fit_[size_t(keep)] = nf;
        }
    }
}

double PlaneSegmenter::weightAt(const Sums& in, int s) const {
  // 1 / sigma_n^2 of segment s's plane at the points' centroid.
  const PixelPlane& f = pixel_planes_[size_t(s)];
  const double x = in.s[0] / in.n, y = in.s[1] / in.n, z = in.s[2] / in.n;
  const double np = f.nx * x + f.ny * y + f.nz * z;
  return 1 / (z * z * (f.a * np * np + f.b));
}

void PlaneSegmenter::addWeighted(const Sums& in, int s, double sign) {
  // The points' moments with one weight, 1 / sigma_n^2 at their centroid.
  // sign -1 takes them out again (plane_step.cpp; with the weight at these
  // points' centroid, which lies within the cell they were added with).
  const double z = in.s[2] / in.n;
  const double w = sign * weightAt(in, s);
  Weighted& a = seg_weighted_[size_t(s)];
  a.w += w * in.n;
  for (int i = 0; i < 3; ++i) a.wp[i] += w * in.s[i], a.s[i] += sign * in.s[i];
  for (int i = 0; i < 6; ++i) a.wpp[i] += w * in.ss[i];
  // sum z^3 to second order about the mean: N zm^3 + 3 zm sum (z - zm)^2
  a.z3 += sign * (in.n * z * z * z + 3 * z * std::max(in.ss[5] - in.n * z * z, 0.0));
  a.count += int(sign * in.n);
}

void PlaneSegmenter::run(const OrganizedCloud& cloud, PlaneSegmentation* out) { run(cloud, cv::Mat(), out); }

void PlaneSegmenter::run(const OrganizedCloud& cloud, const cv::Mat& color_bgr, PlaneSegmentation* out) {
  if (cloud.width != width_ || cloud.height != height_) resize(cloud.width, cloud.height);
  out->labels.create(std::max(height_, 0), std::max(width_, 0), CV_32SC1);
  out->segments.clear();
  out->cells = out->planar_cells = out->regions = out->merged_regions = 0;
  if (coarse_.nx == 0 || coarse_.ny == 0 || cloud.xyz_m.size() < size_t(width_) * height_ * 3) {
    out->labels.setTo(-1);
    return;
  }  // otherwise refinePixels() writes every label
  computeCellColours(color_bgr);
  computeCells(cloud);
  region_sums_.clear(), region_fit_.clear(), region_parent_.clear(), region_cells_.clear();
  region_colour_.clear();
  growRegions(coarse_);
  splitRegions();
  mergeRegions(coarse_, opt_.merge_gap_cells);
  out->cells = int(coarse_.planar.size());
  out->planar_cells = int(std::count(coarse_.planar.begin(), coarse_.planar.end(), uint8_t(1)));
  out->regions = int(region_parent_.size());
  cell_parts_.clear();  // filled by flushCandidates()
  refinePixels(cloud, out);
  coarse_segment_count_ = int(seg_fit_.size());
  finePass(cloud, out);
  splitSteps(cloud, color_bgr, out);
  dissolveCreasePieces(cloud, out);
  residual_first_ = int(seg_fit_.size());
  residualPass(cloud, out);
  out->merged_regions = int(seg_fit_.size());
  finalFit(out);
}

}  // namespace facet::features
