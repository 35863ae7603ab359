// PlaneSegmenter::refinePixels(): every pixel to the nearest candidate plane
// of its cell's neighbourhood within its noise, and the segments' weighted
// moments on the way. See planes.h (step 3) for the method; split out of
// planes.cpp, which holds the cell growing and merging.
#include "core/features/planes.h"

#include "core/features/planes_internal.h"
#include "core/features/simd_clones.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace facet::features {

using internal::kDegToRad;

namespace {

// The pixel test against up to 9 candidate planes runs over runs of
// kGateRun pixels with fixed trip counts and no branches, so the compiler
// vectorises it (it was 60 % of the segmenter's time as a scalar loop over
// pixels and candidates). Float is ample for distances of a few sigma.
constexpr int kGateRun = 16;

struct GatePlane {
  float nx, ny, nz, rho, a, b;  // PixelPlane in float
};

template <class PixelPlane>
GatePlane gatePlane(const PixelPlane& f) {
  return {float(f.nx), float(f.ny), float(f.nz), float(f.rho), float(f.a), float(f.b)};
}

struct PixelGate {
  float x[kGateRun], y[kGateRun], z[kGateRun];
  // The best plane's d^2 and (normalised only) its gate k2 var + floor2; the
  // own plane's d^2 and var.
  float best_d2[kGateRun], best_g[kGateRun], own_d2[kGateRun], own_var[kGateRun];
  int32_t best[kGateRun];
  uint32_t passed[kGateRun];  // bit k: plane k's gate takes the pixel
  // For the n <= kGateRun pixels at p (x y z interleaved; NaN z: invalid):
  // best = the plane with the smallest d^2 (normalised: d^2 over its gate
  // k2 var + floor2, var = z^2 (a (n.p)^2 + b) the noise along its normal)
  // among those whose gate takes the pixel (d^2 <= k2 var + floor2), -1 for
  // none (and for invalid pixels); own_d2 = d^2 for plane `own` where it
  // passes, else +inf, and own_var its var. The normalised comparison
  // cross-multiplies, so the loop has no division.
  template <bool kNormalised>
  void run(const float* p, int n, const GatePlane* planes, int n_planes, float k2, float floor2, int own) {
    const float inf = std::numeric_limits<float>::infinity();
    for (int i = 0; i < kGateRun; ++i) {
      const bool in = i < n;
      x[i] = in ? p[3 * i] : 0.f, y[i] = in ? p[3 * i + 1] : 0.f;
      z[i] = in ? p[3 * i + 2] : std::numeric_limits<float>::quiet_NaN();
    }
    for (int i = 0; i < kGateRun; ++i)
      best_d2[i] = inf, best_g[i] = 1.f, own_d2[i] = inf, own_var[i] = 0.f, best[i] = -1, passed[i] = 0;
    for (int k = 0; k < n_planes; ++k) {
      const GatePlane f = planes[k];
      for (int i = 0; i < kGateRun; ++i) {
        const float np = f.nx * x[i] + f.ny * y[i] + f.nz * z[i];
        const float d = np - f.rho;
        const float d2 = d * d;
        const float var = z[i] * z[i] * (f.a * np * np + f.b);
        const float gate = k2 * var + floor2;
        const bool ok = d2 <= gate;  // false for NaN
        // Ties: the first candidate. (& rather than && keeps the loop branch-free.)
        const bool take = kNormalised ? ok & (d2 * best_g[i] < best_d2[i] * gate) : ok & (d2 < best_d2[i]);
        passed[i] |= uint32_t(ok) << k;
        best_d2[i] = take ? d2 : best_d2[i];
        if constexpr (kNormalised) best_g[i] = take ? gate : best_g[i];
        best[i] = take ? k : best[i];
      }
      if (k != own) continue;
      for (int i = 0; i < kGateRun; ++i) {
        const float np = f.nx * x[i] + f.ny * y[i] + f.nz * z[i];
        const float d = np - f.rho;
        const float var = z[i] * z[i] * (f.a * np * np + f.b);
        own_d2[i] = d * d <= k2 * var + floor2 ? d * d : inf;
        own_var[i] = var;
      }
    }
  }
};

// Pixel i of the last run() goes back to the own plane from the best one
// unless that is nearer by `bonus` sigma^2: in metres against the own
// plane's variance, or (normalised) in units of each plane's own gate
// (own_d2 is +inf when the own plane rejects the pixel).
bool keepOwn(const PixelGate& gate, int i, float bonus, float k2, float floor2, bool normalised) {
  if (!normalised) return gate.own_d2[i] - bonus * gate.own_var[i] <= gate.best_d2[i];
  return k2 * (gate.own_d2[i] / (k2 * gate.own_var[i] + floor2) - gate.best_d2[i] / gate.best_g[i]) <= bonus;
}

}  // namespace

// (The gate runs 16 pixels as two 8-float vectors instead of four with AVX2:
// 30 % fewer instructions.)
FACET_SIMD_CLONES void PlaneSegmenter::refinePixels(const OrganizedCloud& cloud, PlaneSegmentation* out) {
  // Root regions -> candidate segments.
  region_segment_.assign(region_parent_.size(), -1);
  seg_fit_.clear();
  for (size_t r = 0; r < region_parent_.size(); ++r)
    if (findRoot(int(r)) == int(r)) {
      region_segment_[r] = int(seg_fit_.size());
      seg_fit_.push_back(region_fit_[r]);
    }
  seg_weighted_.assign(seg_fit_.size(), Weighted{});
  for (auto& w : seg_weighted_) w.u0 = width_, w.v0 = height_, w.u1 = -1, w.v1 = -1;
  pixel_planes_.resize(seg_fit_.size());
  for (size_t s = 0; s < seg_fit_.size(); ++s) pixel_planes_[s] = pixelPlane(seg_fit_[s]);
  // Per cell: the distinct segments of its 3x3 cell neighbourhood (<= 9).
  for (int cy = 0; cy < coarse_.ny; ++cy)
    for (int cx = 0; cx < coarse_.nx; ++cx) {
      int* cand = &cell_candidates_[10 * (size_t(cy) * coarse_.nx + cx)];
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= coarse_.nx || y >= coarse_.ny) continue;
          const int r = coarse_.region[size_t(y) * coarse_.nx + x];
          if (r < 0) continue;
          const int s = region_segment_[size_t(findRoot(r))];
          if (std::find(cand + 1, cand + 1 + count, s) == cand + 1 + count) cand[1 + count++] = s;
        }
      cand[0] = count;
      // Interior: the cell and its whole neighbourhood are one segment and
      // the cell holds no pixels beyond the grid. Its inliers' moments then
      // come from the cell's sums (weighted at the cell's centroid) instead
      // of per pixel; only the few rejected pixels are summed individually.
      const size_t c = size_t(cy) * coarse_.nx + cx;
      const bool edge = (cx + 1 == coarse_.nx && width_ % opt_.cell_size_px) ||
                        (cy + 1 == coarse_.ny && height_ % opt_.cell_size_px);
      cell_interior_[c] = !edge && count == 1 && coarse_.region[c] >= 0 &&
                          region_segment_[size_t(findRoot(coarse_.region[c]))] == cand[1];
      cell_aux_[c] = Sums{};
    }
  const int C = opt_.cell_size_px;
  // Float is ample for a distance of a few sigma (the gate below vectorises).
  const float k2f = float(opt_.pixel_distance_sigmas * opt_.pixel_distance_sigmas);
  const float floor2f = float(opt_.pixel_distance_floor_m * opt_.pixel_distance_floor_m);
  PixelGate gate;
  const bool normalised = opt_.normalised_assignment;
  const double cos_parallel = std::cos(2 * opt_.merge_angle_deg * kDegToRad);
  // The pixels no candidate takes are summed per fine cell on the way, for
  // the fine pass (plane_fine.cpp), which then needs no pixel scan of its own.
  const bool fine = fine_.nx > 0 && fine_.ny > 0;
  const int F = std::max(fine_.size_px, 1), fine_w = fine_.nx * F, fine_h = fine_.ny * F;
  if (fine) std::fill(fine_.sums.begin(), fine_.sums.end(), Sums{});
  startFreeCounts();  // (the residual pass's: every valid pixel left in no segment)
  const bool counting = residual_bw_ > 0;
  auto addFine = [&](int u, int v, const float* p) {
    if (u < fine_w && v < fine_h) fine_.sums[size_t(v / F) * fine_.nx + u / F].add(p);
  };
  // Cell by cell (the last column / row of cells also takes the pixels beyond
  // the grid), so each cell's candidate list is looked up once.
  for (int cy = 0; cy < coarse_.ny; ++cy)
    for (int cx = 0; cx < coarse_.nx; ++cx) {
      const int u_begin = cx * C, u_end = cx + 1 == coarse_.nx ? width_ : u_begin + C;
      const int v_begin = cy * C, v_end = cy + 1 == coarse_.ny ? height_ : v_begin + C;
      const size_t c = size_t(cy) * coarse_.nx + cx;
      const int* cand = &cell_candidates_[10 * c];
      const int n_cand = cand[0];
      cell_used_[c] = 0;
      if (n_cand == 0) {
        for (int v = v_begin; v < v_end; ++v) {
          std::fill_n(out->labels.ptr<int32_t>(v) + u_begin, u_end - u_begin, -1);
          if (fine) {
            const float* p = cloud.at(u_begin, v);
            for (int u = u_begin; u < u_end; ++u, p += 3)
              if (p[2] == p[2]) addFine(u, v, p);
          }
          if (counting) {
            const float* row = cloud.at(0, v);
            countFreeRun(row, u_begin, u_end, v, [row](int u) { return row[3 * u + 2] == row[3 * u + 2]; });
          }
        }
        continue;
      }
      if (n_cand == 1) {
        // One candidate: plain sums per cell, weighted at the end (see below).
        // Interior cells sum the few rejected pixels, the others the accepted.
        const bool interior = cell_interior_[c];
        const PixelPlane& f = pixel_planes_[size_t(cand[1])];
        Sums& aux = cell_aux_[c];
        if (interior) {
          // Most pixels of the image: a branch-free test the compiler
          // vectorises (float is ample for a distance of a few sigma), then
          // the few rejected valid pixels are summed.
          const float nx = float(f.nx), ny = float(f.ny), nz = float(f.nz), rho = float(f.rho);
          const float a = float(f.a), b = float(f.b);
          const int32_t s = cand[1];
          cell_used_[c] = 1;  // (slot bits: see plane_fine.cpp) nearly always true for an interior cell
          for (int v = v_begin; v < v_end; ++v) {
            int32_t* lab = out->labels.ptr<int32_t>(v) + u_begin;
            const float* p = cloud.at(u_begin, v);
            const int n = u_end - u_begin;
            int rejected = 0;
            for (int i = 0; i < n; ++i) {
              const float x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
              const float np = nx * x + ny * y + nz * z;
              const float d = np - rho;
              const bool inlier = d * d <= k2f * z * z * (a * np * np + b) + floor2f;  // false for NaN
              lab[i] = inlier ? s : -1;
              rejected += !inlier;
            }
            if (rejected == 0) continue;
            for (int i = 0; i < n; ++i)
              if (lab[i] < 0 && p[3 * i + 2] == p[3 * i + 2]) {
                aux.add(p + 3 * i);
                if (fine) addFine(u_begin + i, v, p + 3 * i);
                countFree(u_begin + i, v, p[3 * i + 2]);
              }
          }
          continue;
        }
        GatePlane g[1] = {gatePlane(f)};
        for (int v = v_begin; v < v_end; ++v) {
          int32_t* lab = out->labels.ptr<int32_t>(v);
          const float* p = cloud.at(u_begin, v);
          for (int u0 = u_begin; u0 < u_end; u0 += kGateRun) {
            const int n = std::min(kGateRun, u_end - u0);
            gate.run<false>(p + 3 * (u0 - u_begin), n, g, 1, k2f, floor2f, -1);
            for (int i = 0; i < n; ++i) {
              const float* q = p + 3 * (u0 - u_begin + i);
              if (gate.best[i] >= 0) {
                lab[u0 + i] = cand[1], aux.add(q);  // not interior: the accepted are summed
              } else {
                lab[u0 + i] = -1;
                if (q[2] == q[2]) {
                  if (fine) addFine(u0 + i, v, q);
                  countFree(u0 + i, v, q[2]);
                }
              }
            }
          }
        }
        cell_used_[c] = aux.n > 0;
        continue;
      }
      // Several candidates: plain sums per candidate in this cell, weighted
      // at the cell's end with the weight at their centroid, as for the
      // single-candidate cells (one plane's pixels within a cell are at
      // nearly one depth; a per-pixel weight measured no better and cost a
      // division and ten products per pixel).
      CandidateSums acc;
      acc.reset(n_cand);
      // A cell grown into a region favours that region over planes parallel
      // to it (within twice merge_angle_deg): at range two parallel planes a
      // picture's depth apart are within one pixel's noise of each other,
      // and "nearest plane" would deal the wall's pixels round the picture
      // out to both at random (tilting the picture's fit). Otherwise, and in
      // cells of no region, the nearest candidate takes the pixel.
      int home = -1;  // the candidate this cell grew into, if any
      if (coarse_.region[c] >= 0) {
        const int s_home = region_segment_[size_t(findRoot(coarse_.region[c]))];
        for (int i = 0; i < n_cand; ++i)
          if (cand[1 + i] == s_home) home = i;
      }
      // At a crease (a candidate not parallel to the own region)
      // crease_own_bonus (0.5 by default; 0: the nearest plane) keeps the
      // pixel with the own region too: in the band where both planes are within the
      // noise, "nearest" hands out pixels by their noise, and a narrow strip
      // then keeps only the pixels whose noise agrees with a plane tilted
      // towards its neighbour (two wall strips at 3.1-3.7 m lost 22 % and
      // 41 % of their pixels to the wall beside them and fitted 6 deg off).
      const float own_bonus = float(opt_.own_region_bonus), crease_bonus = float(opt_.crease_own_bonus);
      const int own = own_bonus > 0 || crease_bonus > 0 ? home : -1;
      float bonus[9] = {};  // the own region's bonus against candidate i (0: none)
      if (own >= 0) {
        const PixelPlane& fo = pixel_planes_[size_t(cand[1 + own])];
        for (int i = 0; i < n_cand; ++i) {
          const PixelPlane& f = pixel_planes_[size_t(cand[1 + i])];
          const bool parallel = std::abs(f.nx * fo.nx + f.ny * fo.ny + f.nz * fo.nz) > cos_parallel;
          bonus[i] = i == own ? 0.f : parallel ? own_bonus : crease_bonus;
        }
      }
      GatePlane g[9];
      for (int i = 0; i < n_cand; ++i) g[i] = gatePlane(pixel_planes_[size_t(cand[1 + i])]);
      // crease[i]: the candidates that meet candidate i at a crease (not
      // parallel); a pixel that both gates take is a crease pixel of the one
      // it goes to (its moments: the covariance's crease term).
      uint32_t crease[9] = {};
      const bool crease_term = opt_.crease_covariance > 0;
      for (int i = 0; i < n_cand && crease_term; ++i)
        for (int j = 0; j < n_cand; ++j)
          if (j != i && std::abs(g[i].nx * g[j].nx + g[i].ny * g[j].ny + g[i].nz * g[j].nz) <= cos_parallel)
            crease[i] |= 1u << j;
      // The home candidate takes most of a border cell's pixels, so its sums
      // come from the cell's as in interior cells: only the other candidates'
      // and the rejected pixels are summed one by one (not in the last
      // column / row when it holds pixels beyond the grid, which the cell's
      // sums lack).
      const bool edge = (u_end - u_begin != C) || (v_end - v_begin != C);
      const int sub = edge ? -1 : home;
      const bool subtract = sub >= 0;
      Sums rejected;
      for (int v = v_begin; v < v_end; ++v) {
        int32_t* lab = out->labels.ptr<int32_t>(v);
        const float* p = cloud.at(u_begin, v);
        for (int u0 = u_begin; u0 < u_end; u0 += kGateRun) {
          const int n = std::min(kGateRun, u_end - u0);
          if (normalised)
            gate.run<true>(p + 3 * (u0 - u_begin), n, g, n_cand, k2f, floor2f, own);
          else
            gate.run<false>(p + 3 * (u0 - u_begin), n, g, n_cand, k2f, floor2f, own);
          for (int i = 0; i < n; ++i) {
            const float* q = p + 3 * (u0 - u_begin + i);
            int best = gate.best[i];
            // The own region keeps the pixel unless the other is nearer by its bonus.
            if (best >= 0 && best != own && own >= 0 && bonus[best] > 0 && keepOwn(gate, i, bonus[best], k2f, floor2f, normalised))
              best = own;
            if (best < 0) {
              lab[u0 + i] = -1;
              if (q[2] == q[2]) {
                if (subtract) rejected.add(q);
                if (fine) addFine(u0 + i, v, q);
                countFree(u0 + i, v, q[2]);
              }
              continue;
            }
            lab[u0 + i] = cand[1 + best];
            if (gate.passed[i] & crease[best]) acc.crease[best].add(q);
            if (best != sub) acc.add(best, u0 + i, v, q);
          }
        }
      }
      if (subtract) {
        // The home candidate's sums: the cell's minus the others' and the
        // rejected; its box: the cell's rectangle.
        Sums& h = acc.sums[sub];
        h = coarse_.sums[c];
        h.subtract(rejected);
        for (int i = 0; i < n_cand; ++i)
          if (i != sub) h.subtract(acc.sums[i]);
        if (h.n > 0) acc.u0[sub] = u_begin, acc.u1[sub] = u_end - 1, acc.v0[sub] = v_begin, acc.v1[sub] = v_end - 1;
      }
      flushCandidates(acc, cand, int(c));
      uint16_t used = 0;
      for (int i = 0; i < n_cand; ++i) used |= uint16_t(acc.sums[i].n > 0 ? 1u << i : 0u);
      cell_used_[c] = used;
    }
  // Single-candidate cells: the inliers' sums (interior: cell sums minus the
  // rejected) with the weight at their centroid.
  for (int cy = 0; cy < coarse_.ny; ++cy)
    for (int cx = 0; cx < coarse_.nx; ++cx) {
      const size_t c = size_t(cy) * coarse_.nx + cx;
      if (cell_candidates_[10 * c] != 1) continue;
      const int s = cell_candidates_[10 * c + 1];
      Sums in = cell_aux_[c];
      if (cell_interior_[c]) {
        in = coarse_.sums[c];
        in.subtract(cell_aux_[c]);
      }
      cell_inliers_[c] = in;
      if (in.n <= 0) continue;
      addWeighted(in, s);
      Weighted& a = seg_weighted_[size_t(s)];
      // The cell's rectangle (the last column / row also holds the pixels beyond the grid).
      a.u0 = std::min(a.u0, cx * C), a.u1 = std::max(a.u1, cx + 1 == coarse_.nx ? width_ - 1 : cx * C + C - 1);
      a.v0 = std::min(a.v0, cy * C), a.v1 = std::max(a.v1, cy + 1 == coarse_.ny ? height_ - 1 : cy * C + C - 1);
    }
}

}  // namespace facet::features
