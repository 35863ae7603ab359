// PlaneSegmenter, residual pass: surfaces a few pixels wide (a table leg's
// faces, a door leaf seen edge-on, a table's apron) leave no planar cell of
// either grid, and refinement only hands pixels to segments nearby, so their
// pixels stay unclaimed. Here the unclaimed pixels are grouped into pieces
// of continuous depth, and each piece large enough is searched for planes
// by RANSAC over its own points (the noise model's gate, as in
// refinePixels()), the best-supported plane first, a few per piece. See
// planes.h.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/features/planes.h"
#include "core/features/planes_internal.h"
#include "core/features/simd_clones.h"

namespace facet::features {

namespace {

// Small deterministic generator: the same frame gives the same planes.
struct Lcg {
  uint64_t s;
  uint32_t next() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return uint32_t(s >> 33);
  }
};

// The blocks whose inverse depths' bend is tested (see residualPass()) hold
// at least this many free pixels of 16.
constexpr int kFullBlock = 12;
// A residual plane's normal comes from its inner pixels when they are at
// least this fraction of its pixels (see residualPass()).
constexpr double kMinInnerFraction = 0.3;

}  // namespace

int PlaneSegmenter::residualRoot(int i) {
  while (residual_parent_[size_t(i)] != i) {
    residual_parent_[size_t(i)] = residual_parent_[size_t(residual_parent_[size_t(i)])];
    i = residual_parent_[size_t(i)];
  }
  return i;
}

void PlaneSegmenter::startFreeCounts() {
  residual_bw_ = residual_bh_ = 0;
  if (opt_.residual_min_pixels <= 0) return;
  residual_bw_ = width_ / kResidualBlock, residual_bh_ = height_ / kResidualBlock;
  residual_count_.assign(size_t(residual_bw_) * size_t(residual_bh_), 0);
  residual_zsum_.assign(residual_count_.size(), 0.f);
}

// (8 % fewer instructions with AVX2.)
FACET_SIMD_CLONES void PlaneSegmenter::residualPass(const OrganizedCloud& cloud, PlaneSegmentation* out) {
  const int min_px = opt_.residual_min_pixels;
  if (min_px <= 0) return;
  const int W = width_;
  if (fine_.size_px <= 0) std::fill(coarse_fine_segments_.begin(), coarse_fine_segments_.end(), 0);
  // Free pixels: unclaimed and valid, or of candidates under
  // residual_absorb_px: a narrow surface is often a string of fragments
  // that finalFit() drops (under min_pixels), or has one just over it
  // which a neighbour's gate cut off from the rest (a door frame 2 cm proud
  // of its wall at 2.4 m, a sofa's side). A residual plane that takes a kept
  // candidate's pixels takes them out of its moments too.
  const float* xyz = cloud.xyz_m.data();
  const int n_cand = int(seg_weighted_.size());
  residual_small_.resize(size_t(n_cand) + 1);
  residual_small_[0] = 1;  // label -1
  const int absorb_below = std::max(opt_.min_pixels, opt_.residual_absorb_px);
  for (int s = 0; s < n_cand; ++s) residual_small_[size_t(s) + 1] = seg_weighted_[size_t(s)].count < absorb_below;
  auto freeLabel = [&](int l) { return l < n_cand && residual_small_[size_t(l + 1)]; };
  auto isFree = [&](int u, int v) {
    const float z = xyz[3 * (size_t(v) * size_t(W) + size_t(u)) + 2];
    return freeLabel(out->labels.at<int32_t>(v, u)) && z == z;
  };
  // Pieces are found on 4 x 4 px blocks (a pixel-level union-find cost as
  // much as the refinement on real frames, a fifth of whose pixels are
  // free): a block with at least 4 free pixels is a node, 4-neighbouring
  // nodes whose free pixels' mean depths differ by less than a step (4
  // sigma of a difference, or 3 % of the depth, as LineExtractor's
  // occluding edges) are one piece.
  constexpr int B = kResidualBlock;
  const int bw = residual_bw_, bh = residual_bh_, nb = bw * bh;
  if (nb == 0) return;
  // The pixels of no segment were counted as the passes before left them so
  // (see planes.h); those of the candidates too small to keep are added here:
  // a coarse candidate's in the cells where it took pixels in the refinement
  // (later passes only take pixels from it), others' over their boxes.
  const int C0 = opt_.cell_size_px;
  const int n_coarse = std::min(coarse_segment_count_, n_cand);
  // (A labelled pixel is valid: the gates reject NaN.)
  auto addSmall = [&](int u_begin, int u_end, int v_begin, int v_end, auto&& small) {
    for (int v = v_begin; v < std::min(v_end, bh * B); ++v) {
      const int32_t* lab = out->labels.ptr<int32_t>(v);
      countFreeRun(xyz + 3 * size_t(v) * size_t(W), u_begin, u_end, v, [&](int u) { return small(lab[u]); });
    }
  };
  for (int cy = 0; cy < coarse_.ny; ++cy)
    for (int cx = 0; cx < coarse_.nx; ++cx) {
      const size_t c = size_t(cy) * coarse_.nx + cx;
      const int* cand = &cell_candidates_[10 * c];
      bool any = false;
      for (int i = 1; i <= cand[0]; ++i)
        any = any || (cand[i] < n_coarse && residual_small_[size_t(cand[i]) + 1] && (cell_used_[c] >> (i - 1) & 1));
      if (!any) continue;
      addSmall(cx * C0, cx + 1 == coarse_.nx ? W : (cx + 1) * C0, cy * C0, cy + 1 == coarse_.ny ? height_ : (cy + 1) * C0,
               [&](int l) { return l >= 0 && l < n_coarse && residual_small_[size_t(l) + 1]; });
    }
  for (int s = n_coarse; s < n_cand; ++s) {
    const Weighted& w = seg_weighted_[size_t(s)];
    if (residual_small_[size_t(s) + 1] && w.count > 0 && w.u1 >= w.u0)
      addSmall(w.u0, w.u1 + 1, w.v0, w.v1 + 1, [&](int l) { return l == s; });
  }
  residual_parent_.resize(size_t(nb));
  int free_blocks = 0;
  for (int k = 0; k < nb; ++k) {
    const bool node = residual_count_[size_t(k)] >= 4;
    residual_parent_[size_t(k)] = node ? k : -1;
    free_blocks += node;
  }
  if (free_blocks * B * B / 4 < min_px) return;
  const double sz1 = noise_.sigmaZ(1.0);  // sigma_z = sz1 z^2
  const double k_diff = 4 * std::sqrt(2.0) * sz1;
  auto meanZ = [&](int k) { return double(residual_zsum_[size_t(k)]) / residual_count_[size_t(k)]; };
  auto continuous = [&](double za, double zb) {
    const double zm = std::min(za, zb);
    return std::abs(za - zb) < std::max(0.03 * zm, k_diff * zm * zm);
  };
  // A step smaller than that (a table's legs 35 mm behind its apron at
  // 1.75 m, where 3 % is 52 mm) shows in the second difference of inverse
  // depth along a row or column of blocks, which is zero on any plane
  // (inverse depth is linear in the image over a plane). Its noise: sz1 per
  // pixel (sigma_z / z^2), over a block's mean 1 / sqrt(count), through (1,
  // -2, 1). Only full blocks are tested: a partial block's pixels are not
  // centred in it, which puts its mean off the line by their offset times
  // the slope, large on a surface seen at a grazing angle.
  const double step_sigmas2 = opt_.residual_step_sigmas * opt_.residual_step_sigmas;
  auto bends = [&](int prev, int a, int b) {
    if (step_sigmas2 <= 0 || prev < 0 || residual_parent_[size_t(prev)] < 0) return false;
    const int cp = residual_count_[size_t(prev)], ca = residual_count_[size_t(a)], cb = residual_count_[size_t(b)];
    if (std::min({cp, ca, cb}) < kFullBlock || !continuous(meanZ(prev), meanZ(a))) return false;
    const double e = 1 / meanZ(b) - 2 / meanZ(a) + 1 / meanZ(prev);
    return e * e > step_sigmas2 * sz1 * sz1 * (1.0 / cp + 4.0 / ca + 1.0 / cb);
  };
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      const int k = by * bw + bx;
      if (residual_parent_[size_t(k)] < 0) continue;
      const double z = meanZ(k);
      for (const int step : {1, bw}) {
        if (step == 1 ? bx + 1 >= bw : by + 1 >= bh) continue;
        const int j = k + step;
        if (residual_parent_[size_t(j)] < 0 || !continuous(z, meanZ(j))) continue;
        // The blocks before k and after j in the row or column, if any.
        const int before = step == 1 ? (bx > 0 ? k - 1 : -1) : k - bw;
        const int after = step == 1 ? (bx + 2 < bw ? j + 1 : -1) : (by + 2 < bh ? j + bw : -1);
        if (bends(before, k, j) || bends(after, j, k)) continue;
        const int ra = residualRoot(k), rb = residualRoot(j);
        if (ra != rb) residual_parent_[size_t(std::max(ra, rb))] = std::min(ra, rb);
      }
    }
  // Free pixels per piece (at the root), then the large pieces numbered.
  residual_piece_px_.assign(size_t(nb), 0);
  for (int k = 0; k < nb; ++k)
    if (residual_parent_[size_t(k)] >= 0) {
      residual_parent_[size_t(k)] = residualRoot(k);
      residual_piece_px_[size_t(residual_parent_[size_t(k)])] += residual_count_[size_t(k)];
    }
  residual_pieces_.clear();
  for (int k = 0; k < nb; ++k)
    if (residual_parent_[size_t(k)] == k && residual_piece_px_[size_t(k)] >= min_px) {
      residual_pieces_.push_back(k);
      residual_piece_px_[size_t(k)] = -int(residual_pieces_.size());
    }
  if (residual_pieces_.empty()) return;
  // Each piece's free pixels, grouped (counting sort over its blocks).
  residual_start_.assign(residual_pieces_.size() + 1, 0);
  for (int k = 0; k < nb; ++k) {
    if (residual_parent_[size_t(k)] < 0) continue;
    const int c = residual_piece_px_[size_t(residual_parent_[size_t(k)])];
    if (c < 0) residual_start_[size_t(-c)] += residual_count_[size_t(k)];
  }
  for (size_t k = 0; k < residual_pieces_.size(); ++k) residual_start_[k + 1] += residual_start_[k];
  residual_px_.resize(size_t(residual_start_.back()));
  residual_fill_.assign(residual_start_.begin(), residual_start_.end() - 1);
  for (int k = 0; k < nb; ++k) {
    if (residual_parent_[size_t(k)] < 0) continue;
    const int c = residual_piece_px_[size_t(residual_parent_[size_t(k)])];
    if (c >= 0) continue;
    // (Bounded by the count, which the passes kept exact: a guard.)
    const int u0 = (k % bw) * B, v0 = (k / bw) * B, piece = -c - 1;
    for (int v = v0; v < v0 + B; ++v)
      for (int u = u0; u < u0 + B; ++u)
        if (isFree(u, v) && residual_fill_[size_t(piece)] < residual_start_[size_t(piece) + 1])
          residual_px_[size_t(residual_fill_[size_t(piece)]++)] = v * W + u;
  }

  const double k2 = opt_.pixel_distance_sigmas * opt_.pixel_distance_sigmas;
  const double floor2 = opt_.pixel_distance_floor_m * opt_.pixel_distance_floor_m;
  const double max_tilt_rad = opt_.fine_max_tilt_deg * internal::kDegToRad;
  const int C = opt_.cell_size_px;
  auto gated = [&](const PixelPlane& f, const float* p) {
    const double np = f.nx * p[0] + f.ny * p[1] + f.nz * p[2];
    const double d = np - f.rho;
    return d * d <= k2 * double(p[2]) * p[2] * (f.a * np * np + f.b) + floor2;
  };
  // The acceptance tests of a plane fitted to `in` (count pixels): its
  // pixels fix its normal (a strip a few cm wide at 4 m fits any tilt); it is
  // wide enough to have an inside (in a strip under ~12 px most pixels are
  // edge pixels -- mixed depths, the neighbour's gate -- and the fit tilts
  // towards the surface beside it: a door leaf's edge at 2 m, 10 px wide, 4
  // deg off with a covariance claiming 0.5); and its pixels scatter about it
  // as the noise does (a plane through a leg's two faces does not). `slack`
  // widens all three for the subsample's pre-test.
  auto accepted = [&](const Fit& f, const Sums& in, double count, double slack) {
    const double sigma = sigmaAlong(f.centroid, f.n);
    const double width_px = std::sqrt(12 * std::max(f.lambda_mid, 0.0)) * K_.fx / f.centroid.z();
    return !(max_tilt_rad > 0 && normalStdErrRad(sigma, count, f) > slack * max_tilt_rad) &&
           width_px * slack >= opt_.residual_min_width_px &&
           rmsToPlane(in, f.n, f.rho) <= slack * opt_.residual_max_normalised_rms * sigma;
  };
  Lcg rng{0x9e3779b97f4a7c15ull};
  const int n_cells = int(coarse_.sums.size());
  residual_taken_.clear();
  for (size_t k = 0; k < residual_pieces_.size(); ++k) {
    // The piece's pixels still free, compacted in place as planes take theirs.
    int* px = residual_px_.data() + residual_start_[k];
    int n = residual_fill_[k] - residual_start_[k];
    for (int round = 0; round < opt_.residual_max_planes && n >= min_px; ++round) {
      // RANSAC over a subsample: the plane through 3 pixels that gates most.
      const int stride = std::max(1, n / 200);
      Fit best_fit;
      int best_score = 0;
      for (int h = 0; h < 16; ++h) {
        const float* a = xyz + 3 * size_t(px[rng.next() % uint32_t(n)]);
        const float* b = xyz + 3 * size_t(px[rng.next() % uint32_t(n)]);
        const float* c = xyz + 3 * size_t(px[rng.next() % uint32_t(n)]);
        const Eigen::Vector3d pa(a[0], a[1], a[2]), pb(b[0], b[1], b[2]), pc(c[0], c[1], c[2]);
        Eigen::Vector3d nrm = (pb - pa).cross(pc - pa);
        if (!(nrm.norm() > 1e-9)) continue;
        nrm.normalize();
        Fit f;
        f.n = nrm, f.rho = nrm.dot(pa);
        const PixelPlane pp = pixelPlane(f);
        int score = 0;
        for (int i = 0; i < n; i += stride) score += gated(pp, xyz + 3 * size_t(px[i]));
        if (score > best_score) best_score = score, best_fit = f;
      }
      if (best_score * stride < min_px) break;
      // Refit: twice over the subsample (whose tests, with some slack, reject
      // most pieces before any pass over all their pixels), then over all the
      // gated pixels.
      Fit fit = best_fit;
      bool ok = true;
      for (int iter = 0; iter < 2 && ok; ++iter) {
        const PixelPlane pp = pixelPlane(fit);
        Sums sub;
        for (int i = 0; i < n; i += stride)
          if (gated(pp, xyz + 3 * size_t(px[i]))) sub.add(xyz + 3 * size_t(px[i]));
        ok = sub.n * stride >= min_px;
        if (!ok) break;
        fit = fitPlane(sub, true, ray_noise2_);
        ok = fit.ok && (iter == 0 || accepted(fit, sub, sub.n * stride, 1.3));
      }
      if (!ok) break;
      Sums in;
      const PixelPlane pp_sub = pixelPlane(fit);
      for (int i = 0; i < n; ++i)
        if (gated(pp_sub, xyz + 3 * size_t(px[i]))) in.add(xyz + 3 * size_t(px[i]));
      if (in.n < min_px) break;
      fit = fitPlane(in, true, ray_noise2_);  // (faces the camera)
      if (!fit.ok || !accepted(fit, in, in.n, 1.0)) break;
      // Its normal from its inner pixels, those whose 4 neighbours it takes
      // too: a strip's edge rows are biased (an edge pixel's depth mixes
      // both sides; along a table's apron, 9 px tall at 1.75 m, its top row
      // lies 2 mm behind it), and with a few rows across, one such row
      // tilts the fit by degrees (2.4 deg; 0.7 without the edge pixels).
      // The acceptance tests above stay with all the pixels.
      {
        const PixelPlane pf = pixelPlane(fit);
        auto takes = [&](int u, int v) {
          return u >= 0 && v >= 0 && u < W && v < height_ && isFree(u, v) &&
                 gated(pf, xyz + 3 * (size_t(v) * size_t(W) + size_t(u)));
        };
        Sums inner;
        for (int i = 0; i < n; ++i) {
          const int idx = px[i], u = idx % W, v = idx / W;
          if (takes(u, v) && takes(u - 1, v) && takes(u + 1, v) && takes(u, v - 1) && takes(u, v + 1))
            inner.add(xyz + 3 * size_t(idx));
        }
        // (Too few inner pixels: a strip 2-3 px wide, whose normal the test
        // of its own fit's tilt would not pass anyway.)
        if (inner.n >= kMinInnerFraction * in.n) {
          const Fit fi = fitPlane(inner, true, ray_noise2_);
          if (fi.ok) fit.n = fi.n, fit.rho = fi.n.dot(fit.centroid);
        }
      }
      // The new candidate and its pixels, summed per coarse cell.
      const int q = int(seg_fit_.size());
      seg_fit_.push_back(fit);
      pixel_planes_.push_back(pixelPlane(fit));
      Weighted wq;
      wq.u0 = width_, wq.v0 = height_, wq.u1 = -1, wq.v1 = -1;
      seg_weighted_.push_back(wq);
      const PixelPlane& pp = pixel_planes_.back();
      step_moved_.assign(coarse_.sums.size(), Sums{});
      int kept = 0;
      for (int i = 0; i < n; ++i) {
        const int idx = px[i];
        const float* p = xyz + 3 * size_t(idx);
        if (!gated(pp, p)) {
          px[kept++] = idx;
          continue;
        }
        const int u = idx % W, v = idx / W;
        const int old = out->labels.at<int32_t>(v, u);
        out->labels.at<int32_t>(v, u) = q;
        const int cx = std::min(u / C, coarse_.nx - 1), cy = std::min(v / C, coarse_.ny - 1);
        const int cell = cy * coarse_.nx + cx;
        step_moved_[size_t(cell)].add(p);
        if (old >= 0 && seg_weighted_[size_t(old)].count >= opt_.min_pixels)
          residual_taken_.push_back({old * n_cells + cell, idx});
        Weighted& a = seg_weighted_[size_t(q)];
        a.u0 = std::min(a.u0, u), a.u1 = std::max(a.u1, u), a.v0 = std::min(a.v0, v), a.v1 = std::max(a.v1, v);
      }
      n = kept;
      // Pixels of a kept candidate (under residual_absorb_px): out of its
      // moments, per cell (those of one under min_pixels need not: dropped).
      const size_t parts_before = cell_parts_.size();
      std::sort(residual_taken_.begin(), residual_taken_.end());
      for (size_t b = 0; b < residual_taken_.size();) {
        const int key = residual_taken_[b].first;
        Sums m;
        for (; b < residual_taken_.size() && residual_taken_[b].first == key; ++b)
          m.add(xyz + 3 * size_t(residual_taken_[b].second));
        takeCellSums(key / n_cells, key % n_cells, m, parts_before);
      }
      residual_taken_.clear();
      for (size_t c = 0; c < step_moved_.size(); ++c) {
        const Sums& m = step_moved_[c];
        if (m.n <= 0) continue;
        addWeighted(m, q);
        cell_parts_.push_back({q, m, int(c)});
        // Listed around its cells for mergeCoplanar()'s neighbourhood.
        listAroundCoarseCell(int(c) % coarse_.nx, int(c) / coarse_.nx, q);
      }
    }
  }
}

}  // namespace facet::features
