// PlaneSegmenter, region split: a surface a few centimetres proud of a large
// one (a picture on a wall, a door frame) passes the growing tests at range,
// where one pixel's noise is 2-3 cm, and is absorbed; the region's plane is
// then pulled towards it, which can also keep the wall's halves apart. The
// cells' *means* are far better determined (1-2 mm for a 16 px cell at
// 3.5 m), so each grown region is refitted robustly over its cells: cells
// whose mean lies off the plane by more than their own noise plus a small
// systematic share (split_model_fraction sigma + offset_floor_m) are
// outliers, and connected groups of them become regions of their own, which
// merging will not join back to the region they left. See planes.h.
#include <algorithm>
#include <cmath>

#include "core/features/planes.h"

namespace facet::features {

void PlaneSegmenter::splitRegions() {
  split_pairs_.clear();
  if (opt_.split_min_cells <= 0) return;
  CellGrid& g = coarse_;
  const int R = int(region_parent_.size());
  // Cells grouped by their (root) region: counting sort.
  region_first_.assign(size_t(R) + 1, 0);
  for (size_t c = 0; c < g.region.size(); ++c)
    if (g.region[c] >= 0) ++region_first_[size_t(findRoot(g.region[c])) + 1];
  for (int r = 0; r < R; ++r) region_first_[size_t(r) + 1] += region_first_[size_t(r)];
  region_cell_list_.resize(size_t(region_first_[size_t(R)]));
  region_fill_.assign(region_first_.begin(), region_first_.end() - 1);
  for (size_t c = 0; c < g.region.size(); ++c)
    if (g.region[c] >= 0) region_cell_list_[size_t(region_fill_[size_t(findRoot(g.region[c]))]++)] = int(c);
  cell_outlier_.assign(g.region.size(), 0);

  for (int r = 0; r < R; ++r) {
    const int begin = region_first_[size_t(r)], end = region_first_[size_t(r) + 1];
    if (end - begin < opt_.split_min_cells) continue;
    Fit f = region_fit_[size_t(r)];
    const double N = region_sums_[size_t(r)].n;
    int outliers = 0;
    Sums inliers;
    // A few reweighting rounds: outliers out, refit on the rest.
    for (int iter = 0; iter < 3; ++iter) {
      inliers = Sums{};
      int changed = 0;
      outliers = 0;
      const double sigma_r = sigmaAlong(f.centroid, f.n);
      for (int i = begin; i < end; ++i) {
        const int c = region_cell_list_[size_t(i)];
        const Sums& s = g.sums[size_t(c)];
        const Eigen::Vector3d m(s.s[0] / s.n, s.s[1] / s.n, s.s[2] / s.n);
        const double sigma = sigmaAlong(m, f.n);
        const Eigen::Vector3d d = m - f.centroid;
        const double d_in2 = std::max((d - f.n * f.n.dot(d)).squaredNorm(), 0.0);
        const double var = sigma * sigma / s.n + sigma_r * sigma_r / N * (1 + d_in2 / std::max(f.lambda_mid, 1e-8));
        const double tol =
            opt_.offset_mean_sigmas * std::sqrt(var) + opt_.split_model_fraction * sigma + opt_.offset_floor_m;
        const uint8_t out = std::abs(f.n.dot(m) - f.rho) > tol;
        changed += out != cell_outlier_[size_t(c)];
        cell_outlier_[size_t(c)] = out;
        if (out)
          ++outliers;
        else
          inliers.add(s);
      }
      if (outliers == 0 || inliers.n < 3 * opt_.cell_size_px * opt_.cell_size_px) break;
      const Fit nf = fitPlane(inliers, false, ray_noise2_);
      if (!nf.ok) break;
      f = nf;
      if (changed == 0 && iter > 0) break;
    }
    if (outliers == 0 || inliers.n < 3 * opt_.cell_size_px * opt_.cell_size_px) {
      for (int i = begin; i < end; ++i) cell_outlier_[size_t(region_cell_list_[size_t(i)])] = 0;
      continue;
    }
    region_fit_[size_t(r)] = f;
    region_sums_[size_t(r)] = inliers;
    // Connected groups of outlier cells (4-neighbours, same region).
    for (int i = begin; i < end; ++i) {
      const int seed = region_cell_list_[size_t(i)];
      if (cell_outlier_[size_t(seed)] != 1) continue;
      queue_.clear();
      queue_.push_back(seed);
      cell_outlier_[size_t(seed)] = 2;  // visited
      Sums part;
      for (size_t qi = 0; qi < queue_.size(); ++qi) {
        const int c = queue_[qi];
        part.add(g.sums[size_t(c)]);
        const int cx = c % g.nx, cy = c / g.nx;
        const int nbs[4][2] = {{cx - 1, cy}, {cx + 1, cy}, {cx, cy - 1}, {cx, cy + 1}};
        for (const auto& nb : nbs) {
          if (nb[0] < 0 || nb[1] < 0 || nb[0] >= g.nx || nb[1] >= g.ny) continue;
          const size_t k = size_t(nb[1]) * g.nx + nb[0];
          if (cell_outlier_[k] != 1 || g.region[k] < 0 || findRoot(g.region[k]) != r) continue;
          cell_outlier_[k] = 2;
          queue_.push_back(int(k));
        }
      }
      // Too small to stand alone: the cells stay (their pixels go to the
      // nearest plane in refinement), but no longer shape the region's plane.
      if (int(queue_.size()) < opt_.split_min_part_cells) continue;
      // A step, not a warp: across the part's border the cell means jump by
      // a good share of the part's offset. A real sensor's smooth distortion
      // crosses the tolerance gradually, so neighbours there differ little.
      auto residual = [&](int c) {
        const Sums& s = g.sums[size_t(c)];
        return f.n.dot(Eigen::Vector3d(s.s[0], s.s[1], s.s[2]) / s.n) - f.rho;
      };
      double offset = 0, jump = 0;
      int border = 0;
      for (const int c : queue_) {
        const double rc = residual(c);
        offset += std::abs(rc);
        const int cx = c % g.nx, cy = c / g.nx;
        const int nbs[4][2] = {{cx - 1, cy}, {cx + 1, cy}, {cx, cy - 1}, {cx, cy + 1}};
        for (const auto& nb : nbs) {
          if (nb[0] < 0 || nb[1] < 0 || nb[0] >= g.nx || nb[1] >= g.ny) continue;
          const size_t k = size_t(nb[1]) * g.nx + nb[0];
          if (cell_outlier_[k] != 0 || g.region[k] < 0 || findRoot(g.region[k]) != r) continue;
          jump += std::abs(rc - residual(int(k)));
          ++border;
        }
      }
      offset /= double(queue_.size());
      if (border > 0 && jump / border < opt_.split_step_fraction * offset) continue;
      const Fit pf = fitPlane(part, false, ray_noise2_);
      if (!pf.ok) continue;
      const int q = int(region_sums_.size());
      region_sums_.push_back(part);
      region_fit_.push_back(pf);
      region_parent_.push_back(q);
      region_cells_.push_back(int(queue_.size()));
      Eigen::Vector4d colour = Eigen::Vector4d::Zero();
      for (const int c : queue_) {
        g.region[size_t(c)] = q;
        colour += cellColour(c);
      }
      region_colour_.push_back(colour);
      split_pairs_.push_back({q, r});
    }
    for (int i = begin; i < end; ++i) cell_outlier_[size_t(region_cell_list_[size_t(i)])] = 0;
  }
}

bool PlaneSegmenter::wereSplit(int a, int b) {
  for (const auto& [q, r] : split_pairs_) {
    const int rq = findRoot(q), rr = findRoot(r);
    if ((rq == a && rr == b) || (rq == b && rr == a)) return true;
  }
  return false;
}

}  // namespace facet::features
