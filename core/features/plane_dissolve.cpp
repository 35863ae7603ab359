// PlaneSegmenter, crease pieces: at 3-4.5 m a 16 px cell over a crease (two
// walls, a wall and a window recess) is within 3 sigma of some plane between
// the two, so a few such cells grow into a segment of 500-2000 px whose
// plane is 30-80 deg from either surface (on the synthetic frames of
// tests/planes_test.cpp 21 % of the segments were more than 10 deg off the
// plane most of their pixels lie on). Such a piece is explained by its
// neighbours: 90 % of its pixels are within the refinement's gate of the
// planes of larger segments that meet it at an angle, and two of those take
// 20 % each (a narrow strip beside one wall is that wall's neighbour, not a
// piece of the crease). Its pixels then go to the nearest of those planes
// (or to none), and finalFit() drops it, empty. See planes.h.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/features/planes.h"
#include "core/features/planes_internal.h"

namespace facet::features {

void PlaneSegmenter::dissolveCreasePieces(const OrganizedCloud& cloud, PlaneSegmentation* out) {
  if (opt_.crease_piece_max_px <= 0) return;
  const int W = width_, H = height_, C = opt_.cell_size_px;
  const double k2 = opt_.pixel_distance_sigmas * opt_.pixel_distance_sigmas;
  const double floor2 = opt_.pixel_distance_floor_m * opt_.pixel_distance_floor_m;
  const double cos_parallel = std::cos(2 * opt_.merge_angle_deg * internal::kDegToRad);
  auto gateRatio = [&](int s, const float* p) {
    const PixelPlane& f = pixel_planes_[size_t(s)];
    const double x = p[0], y = p[1], z = p[2];
    const double np = f.nx * x + f.ny * y + f.nz * z;
    const double d2 = (np - f.rho) * (np - f.rho);
    return d2 / (k2 * z * z * (f.a * np * np + f.b) + floor2);
  };
  int32_t* labels = out->labels.ptr<int32_t>(0);
  const size_t S = seg_weighted_.size();
  auto isPiece = [&](size_t si) {
    const Weighted& ws = seg_weighted_[si];  // (candidates under min_pixels are dropped anyway)
    return ws.count >= opt_.min_pixels && ws.count < opt_.crease_piece_max_px && !isStepCandidate(int(si)) &&
           ws.u1 >= ws.u0;
  };
  // The cells whose pixels a coarse candidate can hold: those listing it
  // (refinement gives pixels only to a cell's own candidates). Others (the
  // fine pass's) are scanned over their bounding box.
  piece_cell_start_.assign(S + 1, 0);
  const size_t cells = coarse_.sums.size();
  for (size_t c = 0; c < cells; ++c)
    for (int k = 1; k <= cell_candidates_[10 * c]; ++k) ++piece_cell_start_[size_t(cell_candidates_[10 * c + k]) + 1];
  for (size_t si = 0; si < S; ++si) piece_cell_start_[si + 1] += piece_cell_start_[si];
  piece_cell_list_.resize(size_t(piece_cell_start_[S]));
  piece_cell_fill_.assign(piece_cell_start_.begin(), piece_cell_start_.end() - 1);
  for (size_t c = 0; c < cells; ++c)
    for (int k = 1; k <= cell_candidates_[10 * c]; ++k)
      piece_cell_list_[size_t(piece_cell_fill_[size_t(cell_candidates_[10 * c + k])]++)] = int(c);
  // Whether candidate s took pixels of coarse cell c in the refinement
  // (cell_used_'s slot bits; later passes only take pixels from it).
  auto tookPixels = [&](int c, int s) {
    const int* cand = &cell_candidates_[10 * size_t(c)];
    for (int k = 1; k <= cand[0]; ++k)
      if (cand[k] == s) return (cell_used_[size_t(c)] >> (k - 1) & 1) != 0;
    return false;
  };
  for (size_t si = 0; si < S; ++si) {
    const int s = int(si);
    if (!isPiece(si)) continue;
    const Weighted& ws = seg_weighted_[si];
    const Eigen::Vector3d& n_s = seg_fit_[si].n;
    // The planes that could explain it: for a coarse candidate, the other
    // candidates of the cells that list it (refinement offered its pixels
    // those), larger than a piece and meeting it at an angle; for the fine
    // pass's, the segments its pixels touch. Two are needed.
    int nb[8], n_nb = 0;
    auto consider = [&](int t) {
      if (t < 0 || t == s || n_nb == 8 || std::find(nb, nb + n_nb, t) != nb + n_nb) return;
      if (seg_weighted_[size_t(t)].count < opt_.crease_piece_max_px) return;    // a piece itself
      if (std::abs(seg_fit_[size_t(t)].n.dot(n_s)) >= cos_parallel) return;  // parallel: mergeCoplanar()'s
      nb[n_nb++] = t;
    };
    const bool coarse = s < coarse_segment_count_;
    if (coarse)
      for (int a = piece_cell_start_[si]; a < piece_cell_start_[si + 1]; ++a) {
        const int* cand = &cell_candidates_[10 * size_t(piece_cell_list_[size_t(a)])];
        for (int k = 1; k <= cand[0]; ++k) consider(cand[k]);
      }
    if (coarse && n_nb < 2) continue;
    // Its pixels.
    piece_pixels_.clear();
    int last_considered = s;  // consider() is idempotent: skip runs of one neighbour
    auto scan = [&](int u0, int v0, int u1, int v1) {  // inclusive, within its box
      for (int v = std::max(v0, ws.v0); v <= std::min(v1, ws.v1); ++v) {
        const int32_t* lab = labels + size_t(v) * W;
        for (int u = std::max(u0, ws.u0); u <= std::min(u1, ws.u1); ++u) {
          if (lab[u] != s) continue;
          const int i = v * W + u;
          piece_pixels_.push_back(i);
          if (coarse) continue;
          const int n[4] = {u > 0 ? i - 1 : -1, u + 1 < W ? i + 1 : -1, v > 0 ? i - W : -1, v + 1 < H ? i + W : -1};
          for (int j : n)
            if (j >= 0 && labels[j] != s && labels[j] != last_considered) consider(last_considered = labels[j]);
        }
      }
    };
    if (coarse) {
      for (int a = piece_cell_start_[si]; a < piece_cell_start_[si + 1]; ++a) {
        const int c = piece_cell_list_[size_t(a)], cx = c % coarse_.nx, cy = c / coarse_.nx;
        if (!tookPixels(c, s)) continue;  // none of its pixels there
        scan(cx * C, cy * C, cx + 1 == coarse_.nx ? W - 1 : cx * C + C - 1, cy + 1 == coarse_.ny ? H - 1 : cy * C + C - 1);
      }
    } else {
      scan(ws.u0, ws.v0, ws.u1, ws.v1);
    }
    if (n_nb < 2) continue;
    // Explained: nearly all of its pixels fit one of them, and they are
    // shared by two of them (a piece across a crease; a narrow strip beside
    // one wall is that wall's neighbour, not its part).
    int explained = 0, share[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    const int total = int(piece_pixels_.size());
    // Most candidates are no piece: stop as soon as more pixels than the
    // test allows fit none of the planes (the decision is the same).
    const double min_explained = opt_.crease_piece_explained * total;
    int unexplained = 0;
    piece_best_.resize(piece_pixels_.size());
    for (size_t a = 0; a < piece_pixels_.size() && total - unexplained >= min_explained; ++a) {
      const int i = piece_pixels_[a];
      const float* p = cloud.at(i % W, i / W);
      int best = -1;
      double best_r = 1;
      for (int k = 0; k < n_nb; ++k) {
        const double r = gateRatio(nb[k], p);
        if (r <= best_r) best_r = r, best = k;
      }
      piece_best_[a] = int8_t(best);
      if (best >= 0)
        ++explained, ++share[best];
      else
        ++unexplained;
    }
    int sharing = 0;
    for (int k = 0; k < n_nb; ++k) sharing += share[k] >= opt_.crease_piece_share * total;
    if (explained < min_explained || sharing < 2) continue;
    // Dissolve: each pixel to the nearest neighbouring plane whose gate takes
    // it (or to none), summed per coarse cell as the other passes do (sorted
    // by cell: a fine-pass piece's pixels come in row order); the piece, now
    // empty, is dropped by finalFit().
    int cand[10];
    cand[0] = n_nb;
    for (int k = 0; k < n_nb; ++k) cand[1 + k] = nb[k];
    CandidateSums acc;
    piece_cells_.clear();
    for (size_t a = 0; a < piece_pixels_.size(); ++a) {
      const int i = piece_pixels_[a], u = i % W, v = i / W;
      labels[i] = piece_best_[a] >= 0 ? nb[piece_best_[a]] : -1;
      if (piece_best_[a] < 0) countFree(u, v, cloud.at(u, v)[2]);
      if (piece_best_[a] >= 0)
        piece_cells_.push_back({int(std::min(v / C, coarse_.ny - 1) * coarse_.nx + std::min(u / C, coarse_.nx - 1)), int(a)});
    }
    std::sort(piece_cells_.begin(), piece_cells_.end());
    for (size_t b = 0; b < piece_cells_.size();) {
      acc.reset(n_nb);
      const int cell = piece_cells_[b].first;
      for (; b < piece_cells_.size() && piece_cells_[b].first == cell; ++b) {
        const size_t a = size_t(piece_cells_[b].second);
        const int i = piece_pixels_[a];
        acc.add(piece_best_[a], i % W, i / W, cloud.at(i % W, i / W));
      }
      flushCandidates(acc, cand, -1);
    }
    seg_weighted_[si] = Weighted{};
    seg_weighted_[si].u0 = W, seg_weighted_[si].v0 = H, seg_weighted_[si].u1 = seg_weighted_[si].v1 = -1;
  }
}

}  // namespace facet::features
