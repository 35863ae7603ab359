// PlaneSegmenter, fine pass: surfaces narrower than a coarse cell (a table's
// apron and legs, shelf boards, a door leaf seen edge-on) leave no planar
// 16 px cell, so the coarse pass cannot seed them, and pixel refinement only
// hands pixels to segments nearby. Here the pixels no segment took are tiled
// again with smaller cells that hold only those pixels -- a cell half on the
// apron and half on the (already claimed) table top is then a clean apron
// cell -- grown and merged with the same tests, and their pixels assigned as
// in refinePixels(). See planes.h.
#include <algorithm>
#include <cmath>

#include "core/features/planes.h"
#include "core/features/planes_internal.h"

namespace facet::features {

void PlaneSegmenter::CellGrid::resize(int width, int height, int cell_px) {
  size_px = cell_px;
  nx = cell_px > 0 ? width / cell_px : 0;
  ny = cell_px > 0 ? height / cell_px : 0;
  const size_t n = size_t(nx) * size_t(ny);
  sums.assign(n, Sums{});
  fit.assign(n, Fit{});
  planar.assign(n, 0);
  region.assign(n, -1);
}

void PlaneSegmenter::fineCells(const OrganizedCloud& cloud, PlaneSegmentation* out) {
  const int F = fine_.size_px;
  std::fill(fine_.sums.begin(), fine_.sums.end(), Sums{});
  std::fill(fine_.region.begin(), fine_.region.end(), -1);
  std::fill(fine_.planar.begin(), fine_.planar.end(), uint8_t(0));
  // Candidates that finalFit() will drop (fewer than min_pixels) give their
  // pixels back: the narrow surface is often a string of such fragments.
  seg_small_.resize(seg_weighted_.size());
  for (size_t s = 0; s < seg_weighted_.size(); ++s) seg_small_[s] = seg_weighted_[s].count < opt_.min_pixels;
  const double min_valid = opt_.fine_min_valid_fraction * F * F;
  // Only coarse cells that can hold a fine cell's worth of unclaimed pixels
  // are scanned (F divides the coarse cell size, see Check()): most of the
  // image is inside segments and is skipped.
  const int C = opt_.cell_size_px;
  for (int cy = 0; cy < coarse_.ny; ++cy)
    for (int cx = 0; cx < coarse_.nx; ++cx) {
      const size_t c = size_t(cy) * coarse_.nx + cx;
      const int* cand = &cell_candidates_[10 * c];
      bool small = false;
      for (int i = 1; i <= cand[0]; ++i) small = small || seg_small_[size_t(cand[i])];
      double unclaimed = coarse_.sums[c].n;  // no candidates, or a small one: all valid pixels
      if (cand[0] == 1 && !small)
        unclaimed = cell_interior_[c] ? cell_aux_[c].n : coarse_.sums[c].n - cell_aux_[c].n;
      else if (cand[0] > 1 && !small)
        unclaimed = cell_unclaimed_[c];
      if (unclaimed < min_valid) continue;
      for (int v = cy * C; v < cy * C + C; ++v) {
        int32_t* lab = out->labels.ptr<int32_t>(v);
        const float* p = cloud.at(cx * C, v);
        Sums* row = &fine_.sums[size_t(v / F) * fine_.nx];
        for (int u = cx * C; u < cx * C + C; ++u, p += 3) {
          if (small && lab[u] >= 0 && seg_small_[size_t(lab[u])]) lab[u] = -1;
          if (lab[u] < 0 && p[2] == p[2]) row[u / F].add(p);
        }
      }
    }
  for (size_t c = 0; c < fine_.sums.size(); ++c) {
    const Sums& s = fine_.sums[c];
    if (s.n < min_valid) continue;
    const Fit f = fitPlane(s, false, ray_noise2_);
    fine_.fit[c] = f;
    if (!f.ok) continue;
    const double sigma = sigmaAlong(f.centroid, f.n);
    fine_.planar[c] = f.rms <= opt_.cell_residual_sigmas * sigma + opt_.cell_residual_floor_m;
  }
}

void PlaneSegmenter::finePass(const OrganizedCloud& cloud, PlaneSegmentation* out) {
  if (fine_.size_px <= 0 || fine_.nx == 0 || fine_.ny == 0) return;
  fineCells(cloud, out);
  const size_t first_region = region_sums_.size();
  growRegions(fine_);
  mergeRegions(fine_, 0);
  // Fine regions that could reach min_pixels become candidate segments.
  const int first_segment = int(seg_fit_.size());
  region_segment_.resize(region_parent_.size(), -1);
  const double c = noise_.sigmaZ(1.0);
  const double lu = noise_.options().pixel_sigma_px / K_.fx, lv = noise_.options().pixel_sigma_px / K_.fy;
  for (size_t r = first_region; r < region_parent_.size(); ++r) {
    region_segment_[r] = -1;
    if (findRoot(int(r)) != int(r) || region_sums_[r].n < 0.5 * opt_.min_pixels) continue;
    region_segment_[r] = int(seg_fit_.size());
    seg_fit_.push_back(region_fit_[r]);
    Weighted w;
    w.u0 = width_, w.v0 = height_, w.u1 = -1, w.v1 = -1;
    seg_weighted_.push_back(w);
    const Eigen::Vector3d& n = region_fit_[r].n;
    pixel_planes_.push_back({n.x(), n.y(), n.z(), region_fit_[r].rho, c * c,
                             lu * lu * n.x() * n.x() + lv * lv * n.y() * n.y()});
  }
  std::fill(coarse_fine_segments_.begin(), coarse_fine_segments_.end(), 0);
  if (int(seg_fit_.size()) == first_segment) return;
  finePixels(cloud, first_segment, out);
}

void PlaneSegmenter::finePixels(const OrganizedCloud& cloud, int first_segment, PlaneSegmentation* out) {
  const int F = fine_.size_px, C = opt_.cell_size_px;
  // Per fine cell: the new segments of its 3 x 3 neighbourhood; and each new
  // segment listed in the coarse cells around it (for mergeCoplanar()).
  // Scattered from the few cells that hold a new segment's region.
  for (size_t c = 0; c < fine_.sums.size(); ++c) fine_candidates_[10 * c] = 0;
  for (int cy = 0; cy < fine_.ny; ++cy)
    for (int cx = 0; cx < fine_.nx; ++cx) {
      const int r = fine_.region[size_t(cy) * fine_.nx + cx];
      const int s = r >= 0 ? region_segment_[size_t(findRoot(r))] : -1;
      if (s < 0) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= fine_.nx || y >= fine_.ny) continue;
          int* cand = &fine_candidates_[10 * (size_t(y) * fine_.nx + x)];
          if (cand[0] < 9 && std::find(cand + 1, cand + 1 + cand[0], s) == cand + 1 + cand[0]) cand[1 + cand[0]++] = s;
        }
      const int kx = std::min(cx * F / C, coarse_.nx - 1), ky = std::min(cy * F / C, coarse_.ny - 1);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = kx + dx, y = ky + dy;
          if (x < 0 || y < 0 || x >= coarse_.nx || y >= coarse_.ny) continue;
          int* list = &coarse_fine_segments_[4 * (size_t(y) * coarse_.nx + x)];
          if (list[0] < 3 && std::find(list + 1, list + 1 + list[0], s) == list + 1 + list[0]) list[1 + list[0]++] = s;
        }
    }
  const double k2 = opt_.pixel_distance_sigmas * opt_.pixel_distance_sigmas;
  const double floor2 = opt_.pixel_distance_floor_m * opt_.pixel_distance_floor_m;
  for (int v = 0; v < fine_.ny * F; ++v) {
    int32_t* lab = out->labels.ptr<int32_t>(v);
    const int cy = v / F;
    for (int cx = 0; cx < fine_.nx; ++cx) {
      const int* cand = &fine_candidates_[10 * (size_t(cy) * fine_.nx + cx)];
      if (cand[0] == 0) continue;
      const float* p = cloud.at(cx * F, v);
      for (int u = cx * F; u < cx * F + F; ++u, p += 3) {
        if (lab[u] >= 0 || !(p[2] == p[2])) continue;
        const double x = p[0], y = p[1], z = p[2];
        int best = -1;
        double best_d2 = 0, best_var = 0;
        for (int i = 1; i <= cand[0]; ++i) {
          const PixelPlane& f = pixel_planes_[size_t(cand[i])];
          const double np = f.nx * x + f.ny * y + f.nz * z;
          const double d2 = (np - f.rho) * (np - f.rho);
          const double var = z * z * (f.a * np * np + f.b);
          if (d2 > k2 * var + floor2) continue;
          if (best < 0 || d2 < best_d2) best = cand[i], best_d2 = d2, best_var = var;
        }
        if (best < first_segment) continue;
        lab[u] = best;
        Weighted& a = seg_weighted_[size_t(best)];
        const double w = 1.0 / best_var;
        a.w += w;
        a.wp[0] += w * x, a.wp[1] += w * y, a.wp[2] += w * z;
        a.wpp[0] += w * x * x, a.wpp[1] += w * x * y, a.wpp[2] += w * x * z;
        a.wpp[3] += w * y * y, a.wpp[4] += w * y * z, a.wpp[5] += w * z * z;
        a.z3 += z * z * z;
        a.s[0] += x, a.s[1] += y, a.s[2] += z;
        ++a.count;
        a.u0 = std::min(a.u0, u), a.u1 = std::max(a.u1, u), a.v0 = std::min(a.v0, v), a.v1 = std::max(a.v1, v);
      }
    }
  }
}

}  // namespace facet::features
