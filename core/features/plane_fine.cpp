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
#include <cstdint>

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
  // refinePixels() has summed the unclaimed pixels per fine cell. Candidates
  // that finalFit() will drop (fewer than min_pixels) give their pixels back
  // too: a narrow surface is often a string of such fragments.
  const int F = fine_.size_px, C = opt_.cell_size_px;
  std::fill(fine_.region.begin(), fine_.region.end(), -1);
  std::fill(fine_.planar.begin(), fine_.planar.end(), uint8_t(0));
  seg_small_.resize(seg_weighted_.size());
  bool any_small = false;
  for (size_t s = 0; s < seg_weighted_.size(); ++s) {
    seg_small_[s] = seg_weighted_[s].count > 0 && seg_weighted_[s].count < opt_.min_pixels;
    any_small = any_small || seg_small_[s];
  }
  const int fine_w = fine_.nx * F, fine_h = fine_.ny * F;
  for (int cy = 0; any_small && cy < coarse_.ny; ++cy)
    for (int cx = 0; cx < coarse_.nx; ++cx) {
      const size_t c = size_t(cy) * coarse_.nx + cx;
      const int* cand = &cell_candidates_[10 * c];
      bool small = false;  // a small candidate took pixels here
      for (int i = 1; i <= cand[0]; ++i) small = small || (seg_small_[size_t(cand[i])] && (cell_used_[c] >> (i - 1) & 1));
      if (!small) continue;
      const int u_end = std::min(cx * C + C, fine_w), v_end = std::min(cy * C + C, fine_h);
      for (int v = cy * C; v < v_end; ++v) {
        int32_t* lab = out->labels.ptr<int32_t>(v);
        const float* p = cloud.at(cx * C, v);
        Sums* row = &fine_.sums[size_t(v / F) * fine_.nx];
        for (int u = cx * C; u < u_end; ++u, p += 3)
          if (lab[u] >= 0 && seg_small_[size_t(lab[u])]) lab[u] = -1, row[u / F].add(p), countFree(u, v, p[2]);
      }
    }
  const double min_valid = opt_.fine_min_valid_fraction * F * F;
  for (size_t c = 0; c < fine_.sums.size(); ++c)
    if (fine_.sums[c].n >= min_valid) fitCell(fine_, c);
}

void PlaneSegmenter::finePass(const OrganizedCloud& cloud, PlaneSegmentation* out) {
  if (fine_.size_px <= 0 || fine_.nx == 0 || fine_.ny == 0) return;
  fineCells(cloud, out);
  const size_t first_region = region_sums_.size();
  growRegions(fine_);
  mergeRegions(fine_, 0);
  // Fine regions that could reach min_pixels become candidate segments.
  const int first_segment = int(seg_fit_.size());
  const double fine_max_tilt_rad = opt_.fine_max_tilt_deg * internal::kDegToRad;
  region_segment_.resize(region_parent_.size(), -1);
  for (size_t r = first_region; r < region_parent_.size(); ++r) {
    region_segment_[r] = -1;
    if (findRoot(int(r)) != int(r) || region_sums_[r].n < 0.5 * opt_.min_pixels) continue;
    // A region whose pixels do not fix its normal (a strip a few cm wide at 4 m fits any tilt).
    const Fit& f = region_fit_[r];
    if (fine_max_tilt_rad > 0 && normalStdErrRad(sigmaAlong(f.centroid, f.n), region_sums_[r].n, f) > fine_max_tilt_rad)
      continue;
    region_segment_[r] = int(seg_fit_.size());
    seg_fit_.push_back(region_fit_[r]);
    Weighted w;
    w.u0 = width_, w.v0 = height_, w.u1 = -1, w.v1 = -1;
    seg_weighted_.push_back(w);
    pixel_planes_.push_back(pixelPlane(region_fit_[r]));
  }
  std::fill(coarse_fine_segments_.begin(), coarse_fine_segments_.end(), 0);
  if (int(seg_fit_.size()) == first_segment) return;
  finePixels(cloud, out);
}

void PlaneSegmenter::listAroundCoarseCell(int kx, int ky, int s) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = kx + dx, y = ky + dy;
      if (x < 0 || y < 0 || x >= coarse_.nx || y >= coarse_.ny) continue;
      int* list = &coarse_fine_segments_[4 * (size_t(y) * coarse_.nx + x)];
      if (list[0] < 3 && std::find(list + 1, list + 1 + list[0], s) == list + 1 + list[0]) list[1 + list[0]++] = s;
    }
}

void PlaneSegmenter::finePixels(const OrganizedCloud& cloud, PlaneSegmentation* out) {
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
      listAroundCoarseCell(std::min(cx * F / C, coarse_.nx - 1), std::min(cy * F / C, coarse_.ny - 1), s);
    }
  const double k2 = opt_.pixel_distance_sigmas * opt_.pixel_distance_sigmas;
  const double floor2 = opt_.pixel_distance_floor_m * opt_.pixel_distance_floor_m;
  const bool normalised = opt_.normalised_assignment;
  // Cell by cell, plain sums per candidate weighted at their centroid (as in
  // refinePixels()).
  for (int cy = 0; cy < fine_.ny; ++cy)
    for (int cx = 0; cx < fine_.nx; ++cx) {
      const size_t fc = size_t(cy) * fine_.nx + cx;
      const int* cand = &fine_candidates_[10 * fc];
      const int n_cand = cand[0];
      if (n_cand == 0 || fine_.sums[fc].n <= 0) continue;  // nothing unclaimed here
      CandidateSums acc;
      acc.reset(n_cand);
      for (int v = cy * F; v < cy * F + F; ++v) {
        int32_t* lab = out->labels.ptr<int32_t>(v);
        const float* p = cloud.at(cx * F, v);
        for (int u = cx * F; u < cx * F + F; ++u, p += 3) {
          if (lab[u] >= 0 || !(p[2] == p[2])) continue;
          const double x = p[0], y = p[1], z = p[2];
          int best = -1;
          double best_score = 0;
          for (int i = 0; i < n_cand; ++i) {
            const PixelPlane& f = pixel_planes_[size_t(cand[1 + i])];
            const double np = f.nx * x + f.ny * y + f.nz * z;
            const double d2 = (np - f.rho) * (np - f.rho);
            const double gate = k2 * z * z * (f.a * np * np + f.b) + floor2;
            if (d2 > gate) continue;
            // The refinement's rule: nearest in metres, or in units of the gate.
            const double score = normalised ? d2 / gate : d2;
            if (best < 0 || score < best_score) best = i, best_score = score;
          }
          if (best < 0) continue;
          lab[u] = cand[1 + best];
          acc.add(best, u, v, p);
          countFree(u, v, p[2], -1);
        }
      }
      flushCandidates(acc, cand, -1);
    }
}

}  // namespace facet::features
