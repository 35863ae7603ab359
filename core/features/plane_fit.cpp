// PlaneSegmenter, segment level: the weighted refit of each segment, the
// merging of touching coplanar segments, and the (s1, s2, rho) covariance
// (independent-pixel information plus a cluster-robust term). See planes.h.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/features/planes.h"
#include "core/features/planes_internal.h"

namespace facet::features {

using internal::kDegToRad;
using internal::momentMatrix;
using internal::momentsToMatrix;

namespace {

// A plane's residual r = s1 e1.p + s2 e2.p - rho has J = A (p, 1): the rows
// of A are (e1, 0), (e2, 0), (0, 0, 0, -1), e1 e2 the in-plane axes of S_F.
Eigen::Matrix<double, 3, 4> residualJacobian(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2) {
  Eigen::Matrix<double, 3, 4> A = Eigen::Matrix<double, 3, 4>::Zero();
  A.block<1, 3>(0, 0) = e1.transpose();
  A.block<1, 3>(1, 0) = e2.transpose();
  A(2, 3) = -1;
  return A;
}

// The weighted mean of the points whose moments are M = [sum w p p^T,
// sum w p; sum w p^T, sum w], and their covariance about it.
Eigen::Matrix3d momentCovariance(const Eigen::Matrix4d& M, Eigen::Vector3d* mean) {
  *mean = M.topRightCorner<3, 1>() / M(3, 3);
  return M.topLeftCorner<3, 3>() / M(3, 3) - *mean * mean->transpose();
}

// Weighted PCA: the plane minimising sum_i w_i (n . p_i - rho)^2, from the
// moments M = [sum w p p^T, sum w p; sum w p^T, sum w], into seg's normal
// (towards the camera), offset and frame S_F (x along the largest spread),
// and info = the (s1, s2, rho) information. The residual r_i = s1 e1.p +
// s2 e2.p - rho has J_i = (e1.p, e2.p, -1) = A (p, 1), so sum w J J^T =
// A M A^T. accurate: the iterative eigensolver, else the closed form. When
// the fit degenerates, the normal is *fallback, or nothing changes (false).
// fixed: the normal to use (the plane only takes its offset from M).
bool planeFromMoments(const Eigen::Matrix4d& M, bool accurate, const Eigen::Vector3d* fallback, PlaneSegment* seg,
                      Eigen::Matrix3d* info, const Eigen::Vector3d* fixed = nullptr) {
  Eigen::Vector3d mu;
  const Eigen::Matrix3d C = momentCovariance(M, &mu);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  if (accurate)
    es.compute(C);
  else
    es.computeDirect(C);
  Eigen::Vector3d n = fixed ? *fixed : es.eigenvectors().col(0);
  if (es.info() != Eigen::Success || !n.allFinite()) {
    if (!fallback) return false;
    n = *fallback;
  }
  if (n.dot(mu) > 0) n = -n;
  Eigen::Vector3d ex = es.eigenvectors().col(2);
  ex = (ex - ex.dot(n) * n).normalized();
  if (!ex.allFinite()) ex = n.unitOrthogonal();
  seg->n_camera = n;
  seg->rho_m = n.dot(mu);
  seg->R_camera_segment.col(0) = ex;
  seg->R_camera_segment.col(1) = n.cross(ex);
  seg->R_camera_segment.col(2) = n;
  const Eigen::Matrix<double, 3, 4> A = residualJacobian(ex, seg->R_camera_segment.col(1));
  *info = A * M * A.transpose();
  return true;
}

}  // namespace

void PlaneSegmenter::finalFit(PlaneSegmentation* out) {
  // Drop small segments (and any whose fit degenerates), renumbering the rest.
  seg_remap_.assign(seg_fit_.size(), -1);
  seg_origin_.resize(seg_fit_.size());
  int kept = 0;
  bool dropped = false;
  for (size_t s = 0; s < seg_fit_.size(); ++s) {
    if (seg_weighted_[s].count >= opt_.min_pixels && seg_weighted_[s].w > 0) {
      seg_remap_[s] = kept;
      seg_origin_[size_t(kept)] = int(s);
      if (int(s) != kept) seg_weighted_[size_t(kept)] = seg_weighted_[s];
      ++kept;
    } else if (seg_weighted_[s].count > 0) {
      dropped = true;
    }
  }
  out->segments.resize(size_t(kept));
  seg_info_.resize(size_t(kept)), seg_meat_.resize(size_t(kept));
  seg_cluster_w_.resize(size_t(kept)), seg_clusters_.resize(size_t(kept));
  for (int s = 0; s < kept; ++s) fitSegment(s, &out->segments[size_t(s)]);
  const bool merged = opt_.merge_coplanar_segments && mergeCoplanar(out);
  // One pass renumbers the labels from candidates to the final segments.
  if (dropped || merged || kept != int(seg_fit_.size()))
    for (int v = 0; v < height_; ++v) {
      int32_t* lab = out->labels.ptr<int32_t>(v);
      for (int u = 0; u < width_; ++u)
        if (lab[u] >= 0) lab[u] = seg_remap_[size_t(lab[u])];
    }
  clusterCovariance(out);
}

void PlaneSegmenter::fitSegment(int s, PlaneSegment* out_seg) {
  PlaneSegment& seg = *out_seg;
  {
    const Weighted& a = seg_weighted_[size_t(s)];
    // (No noise-bias correction here, unlike the cell fits: over whole
    // segments it measured worse -- median normal error 0.09 -> 0.17 deg.)
    const Eigen::Matrix4d M = momentMatrix(a.wpp, a.wp, a.w);
    const int origin = seg_origin_[size_t(s)];
    const Eigen::Vector3d& fallback = seg_fit_[size_t(origin)].n;
    // A step split off a larger plane (plane_step.cpp) is parallel to it:
    // a door frame 9 px wide at 3.4 m fits its own normal 60-75 deg off
    // (the noise across its width), so it keeps its parent's. A residual
    // plane keeps its own (plane_residual.cpp): fitted with the depth
    // noise's bias removed and without its edge pixels, where this weighted
    // fit of a strip 9 px wide (a table's apron at 1.75 m) is 5 deg off.
    const bool keep_normal = isStepCandidate(origin) || origin >= residual_first_;
    planeFromMoments(M, true, &fallback, &seg, &seg_info_[size_t(s)], keep_normal ? &fallback : nullptr);
    const Eigen::Vector3d& n = seg.n_camera;
    seg.centroid_camera_m = Eigen::Vector3d(a.s[0], a.s[1], a.s[2]) / a.count;
    seg.pixel_count = a.count;
    seg.area_m2 = a.z3 / (std::abs(seg.rho_m) * K_.fx * K_.fy);  // dA = z^3 / (|rho| fx fy) per pixel
    // sum_i w_i r_i^2 from the weighted moments: (n, -rho)^T M (n, -rho).
    const Eigen::Vector4d plane(n.x(), n.y(), n.z(), -seg.rho_m);
    const double chi2 = plane.dot(M * plane);
    seg.normalised_rms = std::sqrt(std::max(chi2, 0.0) / a.count);
    seg.bbox_px = Eigen::Vector4i(a.u0, a.v0, a.u1, a.v1);
    seg_meat_[size_t(s)].setZero();
    seg_cluster_w_[size_t(s)] = 0;
    seg_clusters_[size_t(s)] = 0;
  }
}

bool PlaneSegmenter::mergeCoplanar(PlaneSegmentation* out) {
  // Cell-level merging misses surfaces whose halves only touch through
  // boundary cells, or whose region planes were tilted by real sensors'
  // low-frequency distortion. Here whole segments that are neighbours, are
  // parallel within merge_angle_deg and whose centroids lie on each other's
  // plane (within offset_model_fraction sigma + offset_floor_m) become one.
  const int S = int(out->segments.size());
  if (S < 2) return false;
  // Neighbourhood from the cells' candidate lists (segments present within
  // one cell of each other), which costs no pixel pass: counts of cells where
  // both are candidates.
  seg_adjacent_.assign(size_t(S) * size_t(S), 0);
  for (size_t c = 0; c < coarse_.planar.size(); ++c) {
    const int* cand = &cell_candidates_[10 * c];
    for (int i = 1; i <= cand[0]; ++i) {
      const int a = seg_remap_[size_t(cand[i])];
      if (a < 0) continue;
      for (int j = i + 1; j <= cand[0]; ++j) {
        const int b = seg_remap_[size_t(cand[j])];
        if (b < 0 || b == a) continue;
        const PlaneSegment &pa = out->segments[size_t(a)], &pb = out->segments[size_t(b)];
        if (seeThrough(c, pa.n_camera, pa.rho_m, pb.n_camera, pb.rho_m)) continue;  // they meet through a gap here
        ++seg_adjacent_[size_t(std::min(a, b)) * S + size_t(std::max(a, b))];
      }
    }
    // Segments that took pixels of this cell and of its right or lower
    // neighbour touch there, even when their regions' cells lie three or
    // more cells apart (a wall seen at a grazing angle whose middle rows of
    // cells were too noisy to grow: no cell has both as candidates).
    const int cx = int(c) % coarse_.nx, cy = int(c) / coarse_.nx;
    for (const size_t k : {cx + 1 < coarse_.nx ? c + 1 : c, cy + 1 < coarse_.ny ? c + size_t(coarse_.nx) : c}) {
      if (k == c) continue;
      const int* cand_k = &cell_candidates_[10 * k];
      for (int i = 1; i <= cand[0]; ++i) {
        if (!(cell_used_[c] >> (i - 1) & 1)) continue;
        const int a = seg_remap_[size_t(cand[i])];
        if (a < 0) continue;
        for (int j = 1; j <= cand_k[0]; ++j) {
          if (!(cell_used_[k] >> (j - 1) & 1)) continue;
          const int b = seg_remap_[size_t(cand_k[j])];
          if (b < 0 || b == a) continue;
          // Counted already where both are candidates of one of the cells.
          if (std::find(cand + 1, cand + 1 + cand[0], cand_k[j]) != cand + 1 + cand[0] ||
              std::find(cand_k + 1, cand_k + 1 + cand_k[0], cand[i]) != cand_k + 1 + cand_k[0])
            continue;
          const PlaneSegment &pa = out->segments[size_t(a)], &pb = out->segments[size_t(b)];
          if (seeThrough(c, pa.n_camera, pa.rho_m, pb.n_camera, pb.rho_m) ||
              seeThrough(k, pa.n_camera, pa.rho_m, pb.n_camera, pb.rho_m))
            continue;
          // Pixels of both in touching cells: stronger evidence of
          // contact than being candidates of one cell, so it counts as two.
          seg_adjacent_[size_t(std::min(a, b)) * S + size_t(std::max(a, b))] += 2;
        }
      }
    }
    // Fine-pass segments around this cell (plane_fine.cpp), against the
    // cell's candidates and each other.
    const int* fine = &coarse_fine_segments_[4 * c];
    for (int i = 1; i <= fine[0]; ++i) {
      const int a = seg_remap_[size_t(fine[i])];
      if (a < 0) continue;
      for (int j = 1; j <= cand[0] + fine[0]; ++j) {
        if (j > cand[0] && j - cand[0] <= i) continue;  // fine pairs once
        const int b = seg_remap_[size_t(j <= cand[0] ? cand[j] : fine[j - cand[0]])];
        if (b >= 0 && b != a) ++seg_adjacent_[size_t(std::min(a, b)) * S + size_t(std::max(a, b))];
      }
    }
  }
  seg_merge_parent_.resize(size_t(S));
  for (int i = 0; i < S; ++i) seg_merge_parent_[size_t(i)] = i;
  auto root = [&](int i) {
    while (seg_merge_parent_[size_t(i)] != i) i = seg_merge_parent_[size_t(i)];
    return i;
  };
  // Mean colour of each segment over its clean cells (see modelFraction()).
  seg_colour_.assign(size_t(S) * 4, 0.0);
  if (have_colour_)
    for (size_t c = 0; c < cell_inliers_.size(); ++c) {
      if (cell_candidates_[10 * c] != 1) continue;
      const int s = seg_remap_[size_t(cell_candidates_[10 * c + 1])];
      if (s < 0) continue;
      const cv::Vec3b& col = cell_colour_.at<cv::Vec3b>(int(c) / coarse_.nx, int(c) % coarse_.nx);
      for (int i = 0; i < 3; ++i) seg_colour_[4 * size_t(s) + i] += col[i];
      seg_colour_[4 * size_t(s) + 3] += 1;
    }
  auto fraction = [&](int a, int b) {
    const double* ca = &seg_colour_[4 * size_t(a)];
    const double* cb = &seg_colour_[4 * size_t(b)];
    if (ca[3] < 1 || cb[3] < 1) return opt_.offset_model_fraction;
    double d = 0;
    for (int i = 0; i < 3; ++i) d = std::max(d, std::abs(ca[i] / ca[3] - cb[i] / cb[3]));
    return d > opt_.colour_step ? opt_.offset_model_fraction_colour_edge : opt_.offset_model_fraction;
  };
  // Segments of a region and of a part split off it (plane_split.cpp) stay apart.
  auto splitApart = [&](int a, int b) {
    for (const auto& [q, r] : split_pairs_) {
      const int sq = region_segment_[size_t(findRoot(q))], sr = region_segment_[size_t(findRoot(r))];
      if (sq < 0 || sr < 0) continue;
      const int kq = seg_remap_[size_t(sq)], kr = seg_remap_[size_t(sr)];
      if ((kq == a && kr == b) || (kq == b && kr == a)) return true;
    }
    return false;
  };
  // The two must still be one plane: the tests above widen with each
  // plane's own uncertainty, which across a narrow strip is large (a table's
  // apron, 9 px tall at 1.75 m, passed them with its leg's face, parallel
  // and 35 mm behind). Their joint fit's mean weighted squared residual may
  // be at most merge_max_chi2_ratio times what the two fits leave apart.
  const double max_ratio = opt_.merge_max_chi2_ratio;
  auto fitTogether = [&](int a, const PlaneSegment& pa, int b, const PlaneSegment& pb) {
    if (max_ratio <= 0) return true;
    const Weighted &wa = seg_weighted_[size_t(a)], &wb = seg_weighted_[size_t(b)];
    const Eigen::Matrix4d M = momentMatrix(wa.wpp, wa.wp, wa.w) + momentMatrix(wb.wpp, wb.wp, wb.w);
    Eigen::Vector3d mu;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(momentCovariance(M, &mu), Eigen::EigenvaluesOnly);
    const double count = double(wa.count) + double(wb.count);
    const double joint = M(3, 3) * std::max(es.eigenvalues()(0), 0.0) / count;
    const double apart = (pa.normalised_rms * pa.normalised_rms * wa.count +
                          pb.normalised_rms * pb.normalised_rms * wb.count) / count;
    return joint <= max_ratio * apart;
  };
  const double cos_merge = std::cos(opt_.merge_angle_deg * kDegToRad);
  bool any = false;
  for (int a = 0; a < S; ++a)
    for (int b = a + 1; b < S; ++b) {
      if (seg_adjacent_[size_t(a) * S + b] < opt_.merge_min_shared_cells) continue;
      const PlaneSegment &pa = out->segments[size_t(a)], &pb = out->segments[size_t(b)];
      // Large planes are fitted from thousands of pixels, so mostly the
      // systematic part of the offset test remains (cf. offsetTolerance()).
      // Small ones (pieces of a table apron from the fine pass) are poorly
      // determined across their short side: their own uncertainty widens
      // both tests -- the angle by 3 sigma of the two normals, the offset by
      // 3 sigma of each plane's prediction at the other's centroid.
      const Eigen::Matrix3d Ca = seg_info_[size_t(a)].inverse() * opt_.merge_covariance_inflation;
      const Eigen::Matrix3d Cb = seg_info_[size_t(b)].inverse() * opt_.merge_covariance_inflation;
      const double var_n = Ca.topLeftCorner<2, 2>().trace() + Cb.topLeftCorner<2, 2>().trace();
      const double cos_ab = pa.n_camera.dot(pb.n_camera);
      if (cos_ab < cos_merge && !(var_n < 0.1 && std::acos(std::min(cos_ab, 1.0)) < 3 * std::sqrt(var_n)))
        continue;
      auto predicted = [](const PlaneSegment& s, const Eigen::Matrix3d& C, const Eigen::Vector3d& p) {
        const Eigen::Vector3d J(s.R_camera_segment.col(0).dot(p), s.R_camera_segment.col(1).dot(p), -1);
        return std::sqrt(std::max(J.dot(C * J), 0.0));
      };
      const double f = fraction(a, b);
      const double ta = f * sigmaAlong(pb.centroid_camera_m, pa.n_camera) + opt_.offset_floor_m +
                        3 * predicted(pa, Ca, pb.centroid_camera_m);
      const double tb = f * sigmaAlong(pa.centroid_camera_m, pb.n_camera) + opt_.offset_floor_m +
                        3 * predicted(pb, Cb, pa.centroid_camera_m);
      if (std::abs(pa.n_camera.dot(pb.centroid_camera_m) - pa.rho_m) > ta ||
          std::abs(pb.n_camera.dot(pa.centroid_camera_m) - pb.rho_m) > tb)
        continue;
      const int ra = root(a), rb = root(b);
      if (ra == rb || splitApart(a, b) || !fitTogether(a, pa, b, pb)) continue;
      seg_merge_parent_[size_t(std::max(ra, rb))] = std::min(ra, rb);
      any = true;
    }
  if (!any) return false;
  // Compact: roots keep their order; members' accumulators join their root's.
  seg_merge_index_.assign(size_t(S), -1);
  int n = 0;
  for (int i = 0; i < S; ++i)
    if (root(i) == i) seg_merge_index_[size_t(i)] = n++;
  for (int i = 0; i < S; ++i) seg_merge_index_[size_t(i)] = seg_merge_index_[size_t(root(i))];
  for (int i = 0; i < S; ++i) {
    const int t = seg_merge_index_[size_t(i)];
    if (root(i) == i) {
      seg_weighted_[size_t(t)] = seg_weighted_[size_t(i)];
      seg_origin_[size_t(t)] = seg_origin_[size_t(i)];
      continue;
    }
    Weighted& d = seg_weighted_[size_t(t)];
    const Weighted& o = seg_weighted_[size_t(i)];
    d.w += o.w, d.z3 += o.z3, d.count += o.count, d.crease_w += o.crease_w;
    for (int k = 0; k < 3; ++k) d.crease_wp[k] += o.crease_wp[k];
    for (int k = 0; k < 6; ++k) d.crease_wpp[k] += o.crease_wpp[k];
    for (int k = 0; k < 3; ++k) d.wp[k] += o.wp[k], d.s[k] += o.s[k];
    for (int k = 0; k < 6; ++k) d.wpp[k] += o.wpp[k];
    d.u0 = std::min(d.u0, o.u0), d.v0 = std::min(d.v0, o.v0), d.u1 = std::max(d.u1, o.u1), d.v1 = std::max(d.v1, o.v1);
  }
  for (int& r : seg_remap_)
    if (r >= 0) r = seg_merge_index_[size_t(r)];
  out->segments.resize(size_t(n));
  for (int s = 0; s < n; ++s) fitSegment(s, &out->segments[size_t(s)]);
  return true;
}

void PlaneSegmenter::clusterMoments(int candidate, const Sums& in, const PlaneSegmentation& out) {
  const int s = seg_remap_[size_t(candidate)];
  if (s < 0 || in.n <= 0) return;
  const PlaneSegment& seg = out.segments[size_t(s)];
  const Eigen::Vector3d p(in.s[0] / in.n, in.s[1] / in.n, in.s[2] / in.n);
  Cluster c;
  c.segment = s;
  c.var = noise_.varianceAlong(p, seg.n_camera);  // one pixel's, at the cluster's mean
  c.M = momentMatrix(in.ss, in.s, in.n);
  clusters_.push_back(c);
}

void PlaneSegmenter::robustRefit(PlaneSegmentation* out) {
  // A segment often holds a sliver of a neighbouring surface along its
  // border -- a door's reveal, a picture's frame, a wall strip behind a
  // table's edge -- within one pixel's noise at 3-4 m, so pixel refinement
  // takes it, but its cells' means are 3-8 standard errors off the plane and
  // tilt it by degrees (measured on tests/planes_test.cpp: the segments'
  // own-surface pixels alone fit 0.07-0.3 deg where the whole segment fits
  // 0.8-3.9 deg). The plane is refitted from the cells (and border-cell
  // parts) with Huber weights on their mean's residual in units of its own
  // standard error, iterated from the least-squares fit. Clean cells (|z| <=
  // robust_cluster_sigmas) keep their weight, so clean segments are unchanged;
  // the labels and the pixel count stay those of the segment.
  const int kept = int(out->segments.size());
  const double k = opt_.robust_cluster_sigmas;
  if (k <= 0) return;
  // Segments with no outlying cell keep their least-squares fit (most of
  // them: only those are refitted, which keeps this step cheap).
  seg_outlying_.assign(size_t(kept), 0);
  for (int it = 0; it < 3; ++it) {
    seg_robust_.assign(size_t(kept), Eigen::Matrix4d::Zero());
    for (const Cluster& c : clusters_) {
      if (it > 0 && !seg_outlying_[size_t(c.segment)]) continue;
      const PlaneSegment& seg = out->segments[size_t(c.segment)];
      const double n = c.M(3, 3);
      const double r = (seg.n_camera.dot(c.M.topRightCorner<3, 1>()) - seg.rho_m * n) / n;  // mean residual
      const double z2 = r * r * n / c.var;  // squared, in units of the mean's standard error
      if (z2 > k * k) seg_outlying_[size_t(c.segment)] = 1;
      seg_robust_[size_t(c.segment)] += (z2 > k * k ? k / std::sqrt(z2) : 1.0) / c.var * c.M;
    }
    for (int s = 0; s < kept; ++s) {
      const Eigen::Matrix4d& M = seg_robust_[size_t(s)];
      if (!seg_outlying_[size_t(s)] || !(M(3, 3) > 0) || isStepCandidate(seg_origin_[size_t(s)])) continue;
      PlaneSegment& seg = out->segments[size_t(s)];
      const Eigen::Vector3d n_before = seg.n_camera;
      bool keep_normal = false;
      if (opt_.robust_min_spread_noise > 0) {
        Eigen::Vector3d mu;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(momentCovariance(M, &mu), Eigen::EigenvaluesOnly);
        keep_normal = es.eigenvalues()(1) < opt_.robust_min_spread_noise * noise_.varianceAlong(mu, n_before);
      }
      planeFromMoments(M, false, nullptr, &seg, &seg_info_[size_t(s)], keep_normal ? &n_before : nullptr);
    }
  }
}

void PlaneSegmenter::clusterCovariance(PlaneSegmentation* out) {
  // The information above assumes independent pixels. Sensor error is not
  // (disparity quantisation, low-frequency distortion) and a segment may hold
  // a sliver of a neighbouring surface, so the covariance adds to the
  // model's a cluster-robust ("sandwich") estimate with the cells as
  // clusters: B^-1 (sum_c g_c g_c^T) B^-1, g_c = sum_{i in c} w_i J_i r_i
  // ~ w_c n_c J(mean_c) r(mean_c). It sees correlated error and model misfit
  // in the spread of the cells' mean residuals. A cell of several segments
  // counts once per segment with that segment's pixels (cell_parts_): those
  // border cells are where slivers of neighbouring surfaces sit, so leaving
  // them out (as before) hid most of the misfit (mean NEES 22.7 -> 15.2 on
  // tests/planes_test.cpp with them alone).
  const int kept = int(out->segments.size());
  clusters_.clear();
  for (size_t c = 0; c < cell_inliers_.size(); ++c)
    if (cell_candidates_[10 * c] == 1) clusterMoments(cell_candidates_[10 * c + 1], cell_inliers_[c], *out);
  for (const CellPart& part : cell_parts_) clusterMoments(part.segment, part.sums, *out);
  robustRefit(out);
  seg_info_inv_.resize(size_t(kept));
  for (int s = 0; s < kept; ++s) seg_info_inv_[size_t(s)] = seg_info_[size_t(s)].inverse();
  for (const Cluster& c : clusters_) {
    const PlaneSegment& seg = out->segments[size_t(c.segment)];
    const double n = c.M(3, 3);
    const Eigen::Vector3d p = c.M.topRightCorner<3, 1>() / n;
    const double var = noise_.varianceAlong(p, seg.n_camera);
    const double w = n / var;
    const double r = seg.n_camera.dot(p) - seg.rho_m;
    const Eigen::Vector3d J(seg.R_camera_segment.col(0).dot(p), seg.R_camera_segment.col(1).dot(p), -1);
    // The residual of a cell with leverage h understates its error by
    // (1 - h) (the fit leans towards it): CR3, the jackknife's correction,
    // which matters for small segments of few cells, whose edge cells have
    // h up to 0.5 (mean NEES 10.3 -> 9.4 on tests/planes_test.cpp; 6.9 -> 6.4
    // with the crease term below).
    const double h = w * J.dot(seg_info_inv_[size_t(c.segment)] * J);
    const Eigen::Vector3d g = (w * r / (1 - std::clamp(h, 0.0, 0.9))) * J;
    seg_meat_[size_t(c.segment)] += g * g.transpose();
    seg_cluster_w_[size_t(c.segment)] += w;
    ++seg_clusters_[size_t(c.segment)];
  }
  for (int s = 0; s < kept; ++s) {
    PlaneSegment& seg = out->segments[size_t(s)];
    const Eigen::Matrix3d& info_inv = seg_info_inv_[size_t(s)];
    Eigen::Matrix3d cov = info_inv * opt_.covariance_inflation;
    const int G = seg_clusters_[size_t(s)];
    if (opt_.cluster_covariance && G >= opt_.min_covariance_clusters) {
      const double scale = seg_weighted_[size_t(s)].w / seg_cluster_w_[size_t(s)] * G / (G - 1.0);
      Eigen::Matrix3d sandwich = info_inv * seg_meat_[size_t(s)] * info_inv * scale;
      if (sandwich.allFinite()) cov += sandwich;
    }
    const Weighted& a = seg_weighted_[size_t(s)];
    if (opt_.crease_covariance > 0 && a.crease_w > 0 && a.crease_w < 0.9 * a.w) {
      // Which of the crease pixels are the segment's is decided by their
      // noise, and the fit moves with that choice: d, the change of (s1, s2,
      // rho) were they left out, to first order (info - I_c)^-1 g_c with
      // I_c = sum_c w J J^T and g_c = sum_c w J r, J = A (p, 1), r = (n, -rho).(p, 1).
      // A narrow wall strip between two walls moves by degrees; a large wall
      // by nothing to speak of.
      const Eigen::Matrix4d Mc = momentMatrix(a.crease_wpp, a.crease_wp, a.crease_w);
      const Eigen::Matrix<double, 3, 4> A = residualJacobian(seg.R_camera_segment.col(0), seg.R_camera_segment.col(1));
      const Eigen::Vector4d plane(seg.n_camera.x(), seg.n_camera.y(), seg.n_camera.z(), -seg.rho_m);
      const Eigen::Matrix3d info_rest = seg_info_[size_t(s)] - A * Mc * A.transpose();
      const Eigen::Vector3d d = info_rest.ldlt().solve(A * Mc * plane);
      if (d.allFinite()) cov += opt_.crease_covariance * d * d.transpose();
    }
    if (!cov.allFinite()) cov = Eigen::Matrix3d::Identity();
    seg.cov_s1_s2_rho = 0.5 * (cov + cov.transpose());
  }
}

}  // namespace facet::features
