// PlaneSegmenter, step split: a door frame or a bookcase back 2 cm proud of
// its wall at 3.5 m is narrower than a cell (9 px for a 6 cm frame) and
// within one pixel's noise (2 cm there) of the wall, so no cell is clean
// enough to seed it, the region split (plane_split.cpp) sees only cells half
// on it, and pixel refinement gives its pixels to the wall. The mean of a
// 4 x 4 px block is four times better determined than a pixel: blocks of a
// segment whose mean lies a few standard errors off the segment's plane seed
// a part, grown (hysteresis) over blocks off it by less with the same sign.
// A part big enough, whose mean is a step off the plane while the blocks 12
// px round it lie on it (a real sensor's smooth warp fails that), takes the
// segment's pixels there whose 5 x 5 mean residual is past half the step,
// as a new candidate on the plane offset by the step. finalFit() refits it
// and never merges it back (it is no cell's candidate). See planes.h.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/features/planes.h"
#include "core/features/planes_internal.h"

namespace facet::features {

namespace {
constexpr int kBlock = internal::kStepBlockPx;
constexpr int kMinBlockPx = 12;  // of its 16 pixels, the segment's
constexpr int kRingBlocks = internal::kStepRingBlocks;
constexpr int kSmoothRadius = 2;  // the 5 x 5 mean residual that decides a pixel
}  // namespace

void PlaneSegmenter::splitSteps(const OrganizedCloud& cloud, const cv::Mat& color_bgr, PlaneSegmentation* out) {
  step_parent_.assign(seg_fit_.size(), -1);
  // Colour is required: below one disparity quantum (37 mm at 3.4 m) a
  // real Kinect's depth shows terraces with sharp edges (7-Scenes: 5-16 mm
  // at 1.5-2.5 m) that no depth test tells from a door frame 2 cm proud of
  // its wall, while the frame differs from the wall in colour too.
  if (opt_.step_seed_sigmas <= 0 || color_bgr.empty() || color_bgr.type() != CV_8UC3 || color_bgr.cols != width_ ||
      color_bgr.rows != height_)
    return;
  const int S = coarse_segment_count_;
  bool any = false;
  for (int s = 0; s < S; ++s) any = any || seg_weighted_[size_t(s)].count >= opt_.step_min_segment_px;
  const int bx = width_ / kBlock, by = height_ / kBlock;
  if (!any || bx < 2 * kRingBlocks || by < 2 * kRingBlocks) return;
  const size_t nb = size_t(bx) * size_t(by);
  // Per block: its segment (-2 mixed, -1 none), count and point sum. Only
  // cells with a large segment among their candidates are read.
  const int C = opt_.cell_size_px;
  step_big_cell_.resize(coarse_.sums.size());
  for (size_t c = 0; c < coarse_.sums.size(); ++c) {
    const int* cand = &cell_candidates_[10 * c];
    bool big = false;
    for (int i = 1; i <= cand[0]; ++i)
      big = big || (cand[i] < S && seg_weighted_[size_t(cand[i])].count >= opt_.step_min_segment_px);
    // Where one pixel's noise is below step_min_m (nearer than 2.1 m on a
    // Kinect), a 2 cm step is several sigma for each pixel: the cell split
    // and pixel refinement already separate it, and real sensors' terraces
    // are what this pass would find there.
    const Sums& cs = coarse_.sums[c];
    big = big && cs.n > 0 && noise_.sigmaZ(cs.s[2] / cs.n) >= opt_.step_min_m;
    step_big_cell_[c] = big;
  }
  step_label_.resize(nb);
  step_count_.resize(nb);
  step_sum_.resize(3 * nb);
  for (int y = 0; y < by; ++y) {
    const int32_t* lab[kBlock];
    const float* row[kBlock];
    for (int r = 0; r < kBlock; ++r) lab[r] = out->labels.ptr<int32_t>(y * kBlock + r), row[r] = cloud.at(0, y * kBlock + r);
    const size_t cell_row = size_t(std::min(y * kBlock / C, coarse_.ny - 1)) * size_t(coarse_.nx);
    for (int x = 0; x < bx; ++x) {
      const size_t k = size_t(y) * size_t(bx) + size_t(x);
      if (!step_big_cell_[cell_row + size_t(std::min(x * kBlock / C, coarse_.nx - 1))]) {
        step_label_[k] = -1;
        continue;
      }
      // Branch-free over the 16 pixels: uniform when the smallest and the
      // largest label of the labelled pixels agree.
      int lo = std::numeric_limits<int>::max(), hi = -1, n = 0;
      float sx = 0, sy = 0, sz = 0;
      for (int r = 0; r < kBlock; ++r)
        for (int i = 0; i < kBlock; ++i) {
          const int u = x * kBlock + i, l = lab[r][u];
          const bool ok = l >= 0;
          const float* q = row[r] + 3 * u;
          lo = std::min(lo, ok ? l : std::numeric_limits<int>::max()), hi = std::max(hi, l), n += ok;
          sx += ok ? q[0] : 0.f, sy += ok ? q[1] : 0.f, sz += ok ? q[2] : 0.f;
        }
      step_label_[k] = n == 0 ? -1 : lo == hi ? lo : -2;
      step_count_[k] = n;
      step_sum_[3 * k] = sx, step_sum_[3 * k + 1] = sy, step_sum_[3 * k + 2] = sz;
    }
  }
  // Each clean block's mean residual against its segment's plane and the
  // standard error of that mean.
  step_r_.assign(nb, 0.f);
  step_se_.assign(nb, 0.f);
  for (size_t k = 0; k < nb; ++k) {
    const int L = step_label_[k];
    if (L < 0 || L >= S || step_count_[k] < kMinBlockPx || seg_weighted_[size_t(L)].count < opt_.step_min_segment_px) {
      step_label_[k] = -1;
      continue;
    }
    const PixelPlane& f = pixel_planes_[size_t(L)];
    const double n = step_count_[k];
    const double x = step_sum_[3 * k] / n, y = step_sum_[3 * k + 1] / n, z = step_sum_[3 * k + 2] / n;
    const double np = f.nx * x + f.ny * y + f.nz * z;
    step_r_[k] = float(np - f.rho);
    step_se_[k] = float(std::sqrt(z * z * (f.a * np * np + f.b) / n));
  }
  // What seeding and growth go by: the block, or where its mean is too
  // uncertain (step_smooth_se_m), its 3 x 3 blocks of the same segment.
  step_dec_r_ = step_r_, step_dec_se_ = step_se_;
  if (opt_.step_smooth_se_m > 0)
    for (int y = 0; y < by; ++y)
      for (int x = 0; x < bx; ++x) {
        const size_t k = size_t(y) * size_t(bx) + size_t(x);
        const int L = step_label_[k];
        if (L < 0 || step_se_[k] < opt_.step_smooth_se_m) continue;
        double n = 0, sum_r = 0, var_sum = 0;
        for (int yy = std::max(y - 1, 0); yy <= std::min(y + 1, by - 1); ++yy)
          for (int xx = std::max(x - 1, 0); xx <= std::min(x + 1, bx - 1); ++xx) {
            const size_t j = size_t(yy) * size_t(bx) + size_t(xx);
            if (step_label_[j] != L) continue;
            const double c = step_count_[j];
            n += c, sum_r += c * step_r_[j], var_sum += c * c * double(step_se_[j]) * step_se_[j];
          }
        step_dec_r_[k] = float(sum_r / n), step_dec_se_[k] = float(std::sqrt(var_sum) / n);
      }
  // Parts: seeds past step_seed_sigmas, grown over 4-neighbours of the same
  // segment past step_grow_sigmas with the same sign; all of them first, so
  // that a part's surroundings below leave out the others (the pieces of a
  // bookcase back between its shelves are not the wall they stand off).
  const double floor = opt_.offset_floor_m;
  step_part_.assign(nb, -1);
  step_mark_.assign(nb, 0);
  step_hole_.assign(nb, 0);
  step_mark_epoch_ = 1, step_hole_epoch_ = 0;  // no block marked
  step_fill_blocks_.clear();
  queue_.clear();  // every part's blocks, part after part
  step_parts_.clear();
  for (size_t seed = 0; seed < nb; ++seed) {
    const int L = step_label_[seed];
    if (L < 0 || step_part_[seed] >= 0) continue;
    const double sign = step_dec_r_[seed] > 0 ? 1.0 : -1.0;
    if (sign * step_dec_r_[seed] <= std::max(opt_.step_seed_sigmas * step_dec_se_[seed] + floor, opt_.step_min_m))
      continue;
    StepPart sp;
    sp.segment = L, sp.sign = sign, sp.begin = int(queue_.size());
    const int part = int(step_parts_.size());
    queue_.push_back(int(seed));
    step_part_[seed] = part;
    for (size_t qi = size_t(sp.begin); qi < queue_.size(); ++qi) {
      const int k = queue_[qi];
      const double n = step_count_[size_t(k)];
      sp.pixels += n, sp.sum_r += n * step_r_[size_t(k)];
      sp.var_sum += n * n * double(step_se_[size_t(k)]) * step_se_[size_t(k)];
      const int x = k % bx, y = k / bx;
      const int nbs[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
      for (const auto& q : nbs) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= bx || q[1] >= by) continue;
        const size_t j = size_t(q[1]) * size_t(bx) + size_t(q[0]);
        if (step_label_[j] != L || step_part_[j] >= 0) continue;
        if (sign * step_dec_r_[j] <= opt_.step_grow_sigmas * step_dec_se_[j] + floor) continue;
        step_part_[j] = part;
        queue_.push_back(int(j));
      }
    }
    sp.end = int(queue_.size());
    step_parts_.push_back(sp);
  }
  struct Accepted {
    int segment, part;
    double offset, pixels;
    int group;
  };
  constexpr int kMaxParts = 32;
  Accepted accepted[kMaxParts];
  int n_accepted = 0;
  for (int part = 0; part < int(step_parts_.size()) && n_accepted < kMaxParts; ++part) {
    const StepPart& sp = step_parts_[size_t(part)];
    const int L = sp.segment;
    const double N = sp.pixels, sign = sp.sign;
    const int* blocks = queue_.data() + sp.begin;
    const int n_blocks = sp.end - sp.begin;
    // Pieces of one step surface (a bookcase back between its shelves)
    // join below; each must be a real part, and small beside its segment,
    // whose plane the step is measured against.
    if (N < 0.25 * opt_.min_pixels || N > opt_.step_max_part_fraction * seg_weighted_[size_t(L)].count) continue;
    const double offset = sp.sum_r / N;
    if (std::abs(offset) <= 4 * std::sqrt(sp.var_sum) / N + floor) continue;
    auto stepTests = [&]() -> bool {
      // A step, not a warp: the segment's blocks kRingBlocks away lie on its
      // plane, well short of the part's offset.
      double ring_n = 0, ring_r = 0;
      stepRing(part, kRingBlocks, &ring_n, &ring_r);
      if (ring_n < 4 * kBlock * kBlock) return false;
      const double jump = sign * (offset - ring_r);
      if (jump < opt_.split_step_fraction * std::abs(offset)) return false;
      // And sharp: across the part's border the residual falls by most of the
      // offset within three blocks (12 px). Real sensors' wobble (Kinect depth
      // on 7-Scenes: blobs 5-15 mm proud over 50-100 px) falls gradually.
      double edge_jump = 0;
      int edges = 0;
      auto inPart = [&](int x, int y) {
        return x >= 0 && y >= 0 && x < bx && y < by && step_part_[size_t(y) * size_t(bx) + size_t(x)] == part;
      };
      auto r = [&](int x, int y) { return double(step_r_[size_t(y) * size_t(bx) + size_t(x)]); };
      for (int b = 0; b < n_blocks; ++b) {
        const int x = blocks[b] % bx, y = blocks[b] / bx;
        const int dirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        for (const auto& d : dirs) {
          const int ox = x + d[0], oy = y + d[1];
          if (!isStepBase(ox, oy, L)) continue;
          const double in = inPart(x - d[0], y - d[1]) ? r(x - d[0], y - d[1]) : r(x, y);
          const double outside = isStepBase(ox + d[0], oy + d[1], L) ? r(ox + d[0], oy + d[1]) : r(ox, oy);
          edge_jump += sign * (in - outside);
          ++edges;
        }
      }
      if (edges < 4 || edge_jump < opt_.step_sharp_fraction * std::abs(offset) * edges) return false;
      // The colour of the part against that of its surroundings (the probes).
      return stepColourDiff(color_bgr, part, kRingBlocks) >= opt_.step_colour_step;
    };
    double offset_used = offset, pixels_used = N;
    if (!stepTests() && !(opt_.step_isolated && isolatedStep(color_bgr, part, &offset_used, &pixels_used))) continue;
    accepted[n_accepted] = {L, part, offset_used, pixels_used, n_accepted};
    ++n_accepted;
  }
  // Parts of one segment at one step (within a quarter of it, or the floor)
  // are one surface: they become one candidate.
  for (int i = 0; i < n_accepted; ++i)
    for (int j = 0; j < i; ++j) {
      const Accepted &a = accepted[i], &b = accepted[j];
      if (b.group != j || a.segment != b.segment || (a.offset > 0) != (b.offset > 0)) continue;
      if (std::abs(a.offset - b.offset) > std::max(0.25 * std::max(std::abs(a.offset), std::abs(b.offset)), floor))
        continue;
      accepted[i].group = j;
      break;
    }
  for (int g = 0; g < n_accepted; ++g) {
    if (accepted[g].group != g) continue;
    double pixels = 0, offset = 0;
    for (int i = g; i < n_accepted; ++i)
      if (accepted[i].group == g) pixels += accepted[i].pixels, offset += accepted[i].pixels * accepted[i].offset;
    if (pixels < opt_.min_pixels) continue;
    offset /= pixels;
    step_moved_px_.clear();
    for (int i = g; i < n_accepted; ++i)
      if (accepted[i].group == g) collectStepPixels(cloud, *out, accepted[i].segment, accepted[i].part, offset);
    if (int(step_moved_px_.size()) >= opt_.min_pixels) moveStepPixels(cloud, out, accepted[g].segment, offset);
  }
}

void PlaneSegmenter::collectStepPixels(const OrganizedCloud& cloud, const PlaneSegmentation& out, int L, int part,
                                       double offset_m) {
  const int bx = width_ / kBlock, by = height_ / kBlock;
  // The part's blocks' box, one block wider (its border blocks straddle the step).
  const StepPart& sp = step_parts_[size_t(part)];
  int x0 = bx, y0 = by, x1 = -1, y1 = -1;
  auto extend = [&](int k) {
    const int x = k % bx, y = k / bx;
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  for (int b = sp.begin; b < sp.end; ++b) extend(queue_[size_t(b)]);
  for (int b = sp.fill_begin; b < sp.fill_end; ++b) extend(step_fill_blocks_[size_t(b)]);
  if (x1 < 0) return;
  x0 = std::max(x0 - 1, 0), y0 = std::max(y0 - 1, 0), x1 = std::min(x1 + 1, bx - 1), y1 = std::min(y1 + 1, by - 1);
  const int u0 = x0 * kBlock, v0 = y0 * kBlock, w = (x1 - x0 + 1) * kBlock, h = (y1 - y0 + 1) * kBlock;
  // Residuals against the segment's plane in the window (NaN: another's pixel).
  const PixelPlane& f = pixel_planes_[size_t(L)];
  const float nan = std::numeric_limits<float>::quiet_NaN();
  step_resid_.assign(size_t(w) * size_t(h), nan);
  for (int v = 0; v < h; ++v) {
    const int32_t* lab = out.labels.ptr<int32_t>(v0 + v) + u0;
    for (int u = 0; u < w; ++u) {
      if (lab[u] != L) continue;
      const float* p = cloud.at(u0 + u, v0 + v);
      step_resid_[size_t(v) * size_t(w) + size_t(u)] = float(f.nx * p[0] + f.ny * p[1] + f.nz * p[2] - f.rho);
    }
  }
  // A pixel moves when its block or a neighbouring one is in the part and
  // the mean residual round it is past half the step.
  const double sign = offset_m > 0 ? 1.0 : -1.0, half = 0.5 * std::abs(offset_m);
  auto nearPart = [&](int u, int v) {
    const int x = (u0 + u) / kBlock, y = (v0 + v) / kBlock;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx >= 0 && yy >= 0 && xx < bx && yy < by && step_part_[size_t(yy) * size_t(bx) + size_t(xx)] == part)
          return true;
      }
    return false;
  };
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (std::isnan(step_resid_[size_t(v) * size_t(w) + size_t(u)]) || !nearPart(u, v)) continue;
      double sum = 0;
      int n = 0;
      for (int dv = std::max(v - kSmoothRadius, 0); dv <= std::min(v + kSmoothRadius, h - 1); ++dv)
        for (int du = std::max(u - kSmoothRadius, 0); du <= std::min(u + kSmoothRadius, w - 1); ++du) {
          const float r = step_resid_[size_t(dv) * size_t(w) + size_t(du)];
          if (!std::isnan(r)) sum += r, ++n;
        }
      if (sign * sum > half * n) step_moved_px_.push_back((v0 + v) * width_ + u0 + u);
    }
}

void PlaneSegmenter::takeCellSums(int L, int c, const Sums& m, size_t parts_end) {
  addWeighted(m, L, -1);
  const int* cand = &cell_candidates_[10 * size_t(c)];
  if (cand[0] == 1 && cand[1] == L) {
    cell_inliers_[size_t(c)].subtract(m);
    return;
  }
  for (size_t k = 0; k < parts_end; ++k)
    if (cell_parts_[k].cell == c && cell_parts_[k].segment == L) {
      cell_parts_[k].sums.subtract(m);
      return;
    }
}

void PlaneSegmenter::moveStepPixels(const OrganizedCloud& cloud, PlaneSegmentation* out, int L, double offset_m) {
  // The new candidate: the segment's plane moved by the step.
  const int q = int(seg_fit_.size());
  Fit nf = seg_fit_[size_t(L)];
  nf.rho += offset_m;
  seg_fit_.push_back(nf);
  step_parent_.push_back(L);
  pixel_planes_.push_back(pixelPlane(nf));
  Weighted wq;
  wq.u0 = width_, wq.v0 = height_, wq.u1 = -1, wq.v1 = -1;
  seg_weighted_.push_back(wq);
  // Relabel, summing the moved pixels per coarse cell.
  const int C = opt_.cell_size_px;
  step_moved_.assign(coarse_.sums.size(), Sums{});
  for (const int i : step_moved_px_) {
    const int u = i % width_, v = i / width_;
    if (out->labels.at<int32_t>(v, u) != L) continue;  // (parts' windows overlap)
    out->labels.at<int32_t>(v, u) = q;
    const int cx = std::min(u / C, coarse_.nx - 1), cy = std::min(v / C, coarse_.ny - 1);
    step_moved_[size_t(cy) * size_t(coarse_.nx) + size_t(cx)].add(cloud.at(u, v));
    Weighted& a = seg_weighted_[size_t(q)];
    a.u0 = std::min(a.u0, u), a.u1 = std::max(a.u1, u), a.v0 = std::min(a.v0, v), a.v1 = std::max(a.v1, v);
  }
  // The moments: out of the segment's accumulators and cell clusters, into
  // the new candidate's (its clusters are cell parts).
  const size_t parts_before = cell_parts_.size();
  for (size_t c = 0; c < step_moved_.size(); ++c) {
    const Sums& m = step_moved_[c];
    if (m.n <= 0) continue;
    takeCellSums(L, int(c), m, parts_before);
    addWeighted(m, q);
    cell_parts_.push_back({q, m, int(c)});
  }
}

}  // namespace facet::features
