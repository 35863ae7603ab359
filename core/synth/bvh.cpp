#include "core/synth/bvh.h"

#include <algorithm>
#include <cmath>

namespace facet::synth {

namespace {
constexpr int kLeafSize = 4;
constexpr int kBins = 12;

float area(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  const Eigen::Vector3f e = (hi - lo).cwiseMax(0.f);
  return 2.f * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
}
}  // namespace

Bvh::Bvh(const std::vector<Triangle>& triangles) {
  const int n = int(triangles.size());
  tris_.reserve(n);
  centroid_.resize(n), lo_.resize(n), hi_.resize(n);
  order_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Triangle& t = triangles[i];
    tris_.push_back({t.a, t.b - t.a, t.c - t.a, t.surface});
    lo_[i] = t.a.cwiseMin(t.b).cwiseMin(t.c);
    hi_[i] = t.a.cwiseMax(t.b).cwiseMax(t.c);
    centroid_[i] = (t.a + t.b + t.c) / 3.f;
    order_[i] = i;
  }
  nodes_.reserve(std::max(1, 2 * n / kLeafSize + 1));
  if (n > 0) build(0, n, 0);
  centroid_.clear(), lo_.clear(), hi_.clear();
  centroid_.shrink_to_fit(), lo_.shrink_to_fit(), hi_.shrink_to_fit();
}

// Binned surface-area heuristic; returns the node index.
int Bvh::build(int begin, int end, int depth) {
  const int index = int(nodes_.size());
  nodes_.push_back({});
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = Eigen::Vector3f::Constant(-1e30f);
  Eigen::Vector3f clo = lo, chi = hi;
  for (int i = begin; i < end; ++i) {
    const int t = order_[i];
    lo = lo.cwiseMin(lo_[t]), hi = hi.cwiseMax(hi_[t]);
    clo = clo.cwiseMin(centroid_[t]), chi = chi.cwiseMax(centroid_[t]);
  }
  nodes_[index].lo = lo, nodes_[index].hi = hi;
  const int count = end - begin;
  if (count <= kLeafSize || depth > 40) {
    nodes_[index].first = begin, nodes_[index].count = count;
    return index;
  }
  int best_axis = -1, best_split = 0;
  float best_cost = float(count) * area(lo, hi);  // cost of a leaf
  for (int axis = 0; axis < 3; ++axis) {
    const float extent = chi[axis] - clo[axis];
    if (extent <= 1e-9f) continue;
    int bin_count[kBins] = {};
    Eigen::Vector3f bin_lo[kBins], bin_hi[kBins];
    for (int b = 0; b < kBins; ++b) bin_lo[b].setConstant(1e30f), bin_hi[b].setConstant(-1e30f);
    for (int i = begin; i < end; ++i) {
      const int t = order_[i];
      const int b = std::min(kBins - 1, int(kBins * (centroid_[t][axis] - clo[axis]) / extent));
      ++bin_count[b];
      bin_lo[b] = bin_lo[b].cwiseMin(lo_[t]), bin_hi[b] = bin_hi[b].cwiseMax(hi_[t]);
    }
    // Sweep from the right to get suffix areas, then from the left.
    float right_area[kBins];
    int right_count[kBins];
    Eigen::Vector3f rlo = Eigen::Vector3f::Constant(1e30f), rhi = Eigen::Vector3f::Constant(-1e30f);
    int rc = 0;
    for (int b = kBins - 1; b > 0; --b) {
      rlo = rlo.cwiseMin(bin_lo[b]), rhi = rhi.cwiseMax(bin_hi[b]), rc += bin_count[b];
      right_area[b] = rc ? area(rlo, rhi) : 0.f, right_count[b] = rc;
    }
    Eigen::Vector3f llo = Eigen::Vector3f::Constant(1e30f), lhi = Eigen::Vector3f::Constant(-1e30f);
    int lc = 0;
    for (int b = 0; b < kBins - 1; ++b) {
      llo = llo.cwiseMin(bin_lo[b]), lhi = lhi.cwiseMax(bin_hi[b]), lc += bin_count[b];
      if (lc == 0 || right_count[b + 1] == 0) continue;
      const float cost = 0.5f * area(lo, hi) + lc * area(llo, lhi) + right_count[b + 1] * right_area[b + 1];
      if (cost < best_cost) best_cost = cost, best_axis = axis, best_split = b;
    }
  }
  int mid;
  if (best_axis < 0) {
    if (count <= 16) {  // no split pays off: a somewhat larger leaf
      nodes_[index].first = begin, nodes_[index].count = count;
      return index;
    }
    mid = begin + count / 2;  // degenerate centroids: split by index
  } else {
    const float extent = chi[best_axis] - clo[best_axis];
    auto* m = std::partition(order_.data() + begin, order_.data() + end, [&](int t) {
      return std::min(kBins - 1, int(kBins * (centroid_[t][best_axis] - clo[best_axis]) / extent)) <= best_split;
    });
    mid = int(m - order_.data());
    if (mid == begin || mid == end) mid = begin + count / 2;
  }
  build(begin, mid, depth + 1);  // left child is index + 1
  const int right = build(mid, end, depth + 1);
  nodes_[index].first = right, nodes_[index].count = 0;
  nodes_[index].axis = best_axis < 0 ? 0 : best_axis;
  return index;
}

namespace {
// Slab test against a node box; returns the entry distance or +inf on a miss.
inline float boxEntry(const float* lo, const float* hi, const float* o, const float* inv, float t_min, float t_max) {
  float t0 = (lo[0] - o[0]) * inv[0], t1 = (hi[0] - o[0]) * inv[0];
  float tn = std::min(t0, t1), tf = std::max(t0, t1);
  t0 = (lo[1] - o[1]) * inv[1], t1 = (hi[1] - o[1]) * inv[1];
  tn = std::max(tn, std::min(t0, t1)), tf = std::min(tf, std::max(t0, t1));
  t0 = (lo[2] - o[2]) * inv[2], t1 = (hi[2] - o[2]) * inv[2];
  tn = std::max(tn, std::min(t0, t1)), tf = std::min(tf, std::max(t0, t1));
  return (tn <= tf && tf >= t_min && tn <= t_max) ? tn : INFINITY;
}
}  // namespace

bool Bvh::hitTriangle(int ti, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max,
                      float* t_out) const {
  const Tri& tri = tris_[ti];
  const Eigen::Vector3f p = d.cross(tri.e2);
  const float det = tri.e1.dot(p);
  if (std::fabs(det) < 1e-12f) return false;
  const float inv_det = 1.f / det;
  const Eigen::Vector3f s = o - tri.a;
  const float u = s.dot(p) * inv_det;
  if (u < 0.f || u > 1.f) return false;
  const Eigen::Vector3f q = s.cross(tri.e1);
  const float v = d.dot(q) * inv_det;
  if (v < 0.f || u + v > 1.f) return false;
  const float t = tri.e2.dot(q) * inv_det;
  if (t <= t_min || t >= t_max) return false;
  *t_out = t;
  return true;
}

template <bool kAny>
bool Bvh::traverse(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max, Hit* hit) const {
  if (nodes_.empty()) return false;
  const float inv[3] = {1.f / d.x(), 1.f / d.y(), 1.f / d.z()};
  const float* op = o.data();
  // A hit already known (from a hint) bounds the search.
  float best = hit->triangle >= 0 ? hit->t : t_max;
  bool found = hit->triangle >= 0;
  if (boxEntry(nodes_[0].lo.data(), nodes_[0].hi.data(), op, inv, t_min, best) == INFINITY) return false;
  // Both children are tested at their parent, the nearer is entered first
  // and the farther kept with its entry distance, so it is skipped once a
  // closer hit is known.
  struct Entry { int node; float t; };
  Entry stack[64];
  int top = 0;
  int current = 0;
  while (true) {
    const Node& node = nodes_[current];
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const int ti = order_[i];
        float t;
        if (!hitTriangle(ti, o, d, t_min, best, &t)) continue;
        if (kAny) {
          hit->triangle = ti;
          return true;
        }
        best = t, found = true;
        hit->t = t, hit->triangle = ti, hit->surface = tris_[ti].surface;
      }
    } else {
      const int a = current + 1, b = node.first;
      const float ta = boxEntry(nodes_[a].lo.data(), nodes_[a].hi.data(), op, inv, t_min, best);
      const float tb = boxEntry(nodes_[b].lo.data(), nodes_[b].hi.data(), op, inv, t_min, best);
      if (ta != INFINITY && tb != INFINITY) {
        const bool a_first = ta <= tb;
        if (top < 64) stack[top++] = {a_first ? b : a, a_first ? tb : ta};
        current = a_first ? a : b;
        continue;
      }
      if (ta != INFINITY) { current = a; continue; }
      if (tb != INFINITY) { current = b; continue; }
    }
    // Pop the next subtree that can still hold a closer hit.
    while (top > 0 && stack[top - 1].t > best) --top;
    if (top == 0) break;
    current = stack[--top].node;
  }
  return found;
}

Hit Bvh::intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max, int hint) const {
  Hit hit;
  float t;
  if (hint >= 0 && hint < int(tris_.size()) && hitTriangle(hint, o, d, t_min, t_max, &t))
    hit.t = t, hit.triangle = hint, hit.surface = tris_[hint].surface;
  traverse<false>(o, d, t_min, t_max, &hit);
  return hit;
}

bool Bvh::occluded(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max, int* hint) const {
  float t;
  if (hint && *hint >= 0 && *hint < int(tris_.size()) && hitTriangle(*hint, o, d, t_min, t_max, &t)) return true;
  Hit hit;
  const bool blocked = traverse<true>(o, d, t_min, t_max, &hit);
  if (blocked && hint) *hint = hit.triangle;
  return blocked;
}

}  // namespace facet::synth
