// PlaneSegmenter, step split of isolated parts (see plane_step.cpp). A
// bookcase back between its shelves and its side, or at the image border, is
// a piece of the wall's segment that other segments enclose: a step part
// there has no wall beside it to be sharp against, and the blocks the
// hysteresis left out (one in five on a 2 cm step at 3.5 m, where a block's
// mean is 5-10 mm uncertain) are all the "surroundings" the ordinary tests
// see, so its jump and colour read as those of the back itself. Filled --
// the blocks nearer its offset than the plane, and the holes it encloses --
// such a part touches no block of its segment. Its offset, its size and its
// colour against the segment's blocks farther out then decide.
#include <algorithm>
#include <cmath>

#include "core/features/planes.h"
#include "core/features/planes_internal.h"

namespace facet::features {

namespace {
constexpr int kBlock = internal::kStepBlockPx;
constexpr int kRingBlocks = internal::kStepRingBlocks;
constexpr int kMaxRingBlocks = 9;  // the surroundings are looked for up to this far
constexpr int kMaxHoleBlocks = 16;  // base components this small that a part encloses are its holes
}  // namespace

bool PlaneSegmenter::isStepBase(int x, int y, int segment) const {
  const int bx = width_ / kBlock, by = height_ / kBlock;
  if (x < 0 || y < 0 || x >= bx || y >= by) return false;
  const size_t j = size_t(y) * size_t(bx) + size_t(x);
  return step_label_[j] == segment && step_part_[j] < 0 && step_mark_[j] != step_mark_epoch_;
}

void PlaneSegmenter::stepRing(int part, int ring, double* pixels, double* mean_r) const {
  const StepPart& sp = step_parts_[size_t(part)];
  const int bx = width_ / kBlock;
  double n = 0, sum = 0;
  auto add = [&](int k) {
    const int x = k % bx, y = k / bx;
    const int probes[4][2] = {{x - ring, y}, {x + ring, y}, {x, y - ring}, {x, y + ring}};
    for (const auto& q : probes)
      if (isStepBase(q[0], q[1], sp.segment)) {
        const size_t j = size_t(q[1]) * size_t(bx) + size_t(q[0]);
        n += step_count_[j], sum += step_count_[j] * double(step_r_[j]);
      }
  };
  for (int b = sp.begin; b < sp.end; ++b) add(queue_[size_t(b)]);
  for (int b = sp.fill_begin; b < sp.fill_end; ++b) add(step_fill_blocks_[size_t(b)]);
  *pixels = n, *mean_r = n > 0 ? sum / n : 0.0;
}

double PlaneSegmenter::stepColourDiff(const cv::Mat& color_bgr, int part, int ring) const {
  const StepPart& sp = step_parts_[size_t(part)];
  const int bx = width_ / kBlock;
  Eigen::Vector3d colour_part = Eigen::Vector3d::Zero(), colour_ring = Eigen::Vector3d::Zero();
  double n_part = 0, n_ring = 0;
  auto addColour = [&](int x, int y, Eigen::Vector3d* sum, double* n) {
    for (int v = y * kBlock; v < (y + 1) * kBlock; ++v) {
      const cv::Vec3b* row = color_bgr.ptr<cv::Vec3b>(v) + x * kBlock;
      for (int i = 0; i < kBlock; ++i) *sum += Eigen::Vector3d(row[i][0], row[i][1], row[i][2]);
    }
    *n += kBlock * kBlock;
  };
  auto add = [&](int k) {
    const int x = k % bx, y = k / bx;
    addColour(x, y, &colour_part, &n_part);
    const int probes[4][2] = {{x - ring, y}, {x + ring, y}, {x, y - ring}, {x, y + ring}};
    for (const auto& q : probes)
      if (isStepBase(q[0], q[1], sp.segment)) addColour(q[0], q[1], &colour_ring, &n_ring);
  };
  for (int b = sp.begin; b < sp.end; ++b) add(queue_[size_t(b)]);
  for (int b = sp.fill_begin; b < sp.fill_end; ++b) add(step_fill_blocks_[size_t(b)]);
  return n_ring > 0 && n_part > 0 ? (colour_part / n_part - colour_ring / n_ring).cwiseAbs().maxCoeff() : 0.0;
}

bool PlaneSegmenter::isolatedStep(const cv::Mat& color_bgr, int part, double* offset_m, double* pixels) {
  StepPart& sp = step_parts_[size_t(part)];
  const int L = sp.segment, bx = width_ / kBlock;
  const double sign = sp.sign, half = 0.5 * std::abs(sp.sum_r / sp.pixels);
  ++step_mark_epoch_;  // the fill is marked with it; isStepBase() leaves it out
  const int fill_begin = int(step_fill_blocks_.size());
  auto reject = [&]() {
    step_fill_blocks_.resize(size_t(fill_begin));
    sp.fill_begin = sp.fill_end = 0;
    ++step_mark_epoch_;
    return false;
  };
  auto index = [&](int x, int y) { return size_t(y) * size_t(bx) + size_t(x); };
  // Every block of the part and of its fill, in order, while the fill grows.
  auto forEachBlock = [&](auto&& f) {
    for (int b = sp.begin; b < sp.end; ++b) f(queue_[size_t(b)]);
    for (size_t b = size_t(fill_begin); b < step_fill_blocks_.size(); ++b) f(step_fill_blocks_[b]);
  };
  auto join = [&](size_t j) {
    step_mark_[j] = step_mark_epoch_;
    step_fill_blocks_.push_back(int(j));
  };
  // The blocks next to it nearer its offset than the plane.
  forEachBlock([&](int k) {
    const int x = k % bx, y = k / bx;
    const int nbs[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
    for (const auto& q : nbs)
      if (isStepBase(q[0], q[1], L) && sign * step_r_[index(q[0], q[1])] > half) join(index(q[0], q[1]));
  });
  // Its holes: components of the segment's other blocks that reach no
  // further than kMaxHoleBlocks before the part or another segment.
  ++step_hole_epoch_;
  forEachBlock([&](int k) {
    const int x = k % bx, y = k / bx;
    const int nbs[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
    for (const auto& q : nbs) {
      if (!isStepBase(q[0], q[1], L) || step_hole_[index(q[0], q[1])] == step_hole_epoch_) continue;
      step_hole_queue_.clear();
      step_hole_queue_.push_back(int(index(q[0], q[1])));
      step_hole_[index(q[0], q[1])] = step_hole_epoch_;
      bool closed = true;
      for (size_t h = 0; h < step_hole_queue_.size() && closed; ++h) {
        const int hx = step_hole_queue_[h] % bx, hy = step_hole_queue_[h] / bx;
        const int around[4][2] = {{hx - 1, hy}, {hx + 1, hy}, {hx, hy - 1}, {hx, hy + 1}};
        for (const auto& a : around) {
          if (!isStepBase(a[0], a[1], L) || step_hole_[index(a[0], a[1])] == step_hole_epoch_) continue;
          if (int(step_hole_queue_.size()) >= kMaxHoleBlocks) {
            closed = false;
            break;
          }
          step_hole_[index(a[0], a[1])] = step_hole_epoch_;
          step_hole_queue_.push_back(int(index(a[0], a[1])));
        }
      }
      if (closed)
        for (const int h : step_hole_queue_) join(size_t(h));
    }
  });
  // Isolated: no block of the segment touches it.
  bool touches = false;
  forEachBlock([&](int k) {
    const int x = k % bx, y = k / bx;
    touches = touches || isStepBase(x - 1, y, L) || isStepBase(x + 1, y, L) || isStepBase(x, y - 1, L) ||
              isStepBase(x, y + 1, L);
  });
  if (touches) return reject();
  double N = 0, sum_r = 0, var_sum = 0;
  forEachBlock([&](int k) {
    const double n = step_count_[size_t(k)];
    N += n, sum_r += n * step_r_[size_t(k)], var_sum += n * n * double(step_se_[size_t(k)]) * step_se_[size_t(k)];
  });
  const double offset = sum_r / N;
  if (N > opt_.step_max_part_fraction * seg_weighted_[size_t(L)].count ||
      std::abs(offset) <= 4 * std::sqrt(var_sum) / N + opt_.offset_floor_m || std::abs(offset) < opt_.step_min_m)
    return reject();
  // The segment's blocks round it, the nearest ring that has enough of them,
  // lie on its plane, well short of its offset.
  sp.fill_begin = fill_begin, sp.fill_end = int(step_fill_blocks_.size());
  int ring = kRingBlocks;
  double ring_n = 0, ring_r = 0;
  for (; ring <= kMaxRingBlocks; ring += kRingBlocks) {
    stepRing(part, ring, &ring_n, &ring_r);
    if (ring_n >= 4 * kBlock * kBlock) break;
  }
  if (ring > kMaxRingBlocks || sign * (offset - ring_r) < opt_.split_step_fraction * std::abs(offset) ||
      stepColourDiff(color_bgr, part, ring) < opt_.step_colour_step)
    return reject();
  for (int b = sp.fill_begin; b < sp.fill_end; ++b) step_part_[size_t(step_fill_blocks_[size_t(b)])] = part;
  ++step_mark_epoch_;
  *offset_m = offset, *pixels = N;
  return true;
}

}  // namespace facet::features
