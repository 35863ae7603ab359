#include "core/synth/bvh.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>

namespace facet::synth {

namespace {
constexpr int kLeafSize = 2;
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
  if (n > 0) {
    build(0, n, 0);
    nodes4_.reserve(nodes_.size() / 2 + 1);
    collapse(0);
  }
  nodes_.clear(), nodes_.shrink_to_fit();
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

__attribute__((always_inline)) inline bool Bvh::hitTriangle(int ti, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max,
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

int Bvh::collapse(int b) {
  const int index = int(nodes4_.size());
  nodes4_.push_back({});
  // Up to four descendants: open the largest inner one until there are four.
  std::vector<int> kids;
  if (nodes_[b].count > 0) kids.push_back(b);
  else kids = {b + 1, nodes_[b].first};
  while (kids.size() < 4) {
    int best = -1;
    float best_area = -1;
    for (size_t k = 0; k < kids.size(); ++k) {
      const Node& c = nodes_[kids[k]];
      if (c.count > 0) continue;
      const float a = area(c.lo, c.hi);
      if (a > best_area) best_area = a, best = int(k);
    }
    if (best < 0) break;
    const int open = kids[best];
    kids[best] = open + 1;
    kids.push_back(nodes_[open].first);
  }
  Node4 node{};
  for (int k = 0; k < 4; ++k) {
    node.minx[k] = node.miny[k] = node.minz[k] = 1e30f;
    node.maxx[k] = node.maxy[k] = node.maxz[k] = -1e30f;
    node.child[k] = 0, node.count[k] = 0;
  }
  node.valid = 0;
  for (size_t k = 0; k < kids.size(); ++k) {
    const Node& c = nodes_[kids[k]];
    node.minx[k] = c.lo.x(), node.miny[k] = c.lo.y(), node.minz[k] = c.lo.z();
    node.maxx[k] = c.hi.x(), node.maxy[k] = c.hi.y(), node.maxz[k] = c.hi.z();
    node.valid |= 1 << k;
    if (c.count > 0) node.child[k] = c.first, node.count[k] = c.count;
  }
  nodes4_[index] = node;
  for (size_t k = 0; k < kids.size(); ++k)
    if (nodes_[kids[k]].count == 0) {
      const int child = collapse(kids[k]);
      nodes4_[index].child[k] = child;
    }
  return index;
}

template <bool kAny>
bool Bvh::traverse(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max, Hit* hit) const {
  if (nodes4_.empty()) return false;
  // A zero direction component would give 0 * inf = NaN in the slab test.
  auto safe_inv = [](float x) { return 1.f / (std::fabs(x) > 1e-12f ? x : std::copysign(1e-12f, x)); };
  const __m128 ox = _mm_set1_ps(o.x()), oy = _mm_set1_ps(o.y()), oz = _mm_set1_ps(o.z());
  const __m128 ix = _mm_set1_ps(safe_inv(d.x())), iy = _mm_set1_ps(safe_inv(d.y())), iz = _mm_set1_ps(safe_inv(d.z()));
  const __m128 tmin_ray = _mm_set1_ps(t_min);
  // A hit already known (from a hint) bounds the search.
  float best = hit->triangle >= 0 ? hit->t : t_max;
  bool found = hit->triangle >= 0;
  struct Entry {
    int ref, count;  // count > 0: a leaf starting at ref; else node ref
    float t;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = {0, 0, -INFINITY};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.t > best) continue;
    if (e.count > 0) {
      for (int i = e.ref; i < e.ref + e.count; ++i) {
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
      continue;
    }
    const Node4& n = nodes4_[e.ref];
    const __m128 t0x = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.minx), ox), ix);
    const __m128 t1x = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.maxx), ox), ix);
    const __m128 t0y = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.miny), oy), iy);
    const __m128 t1y = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.maxy), oy), iy);
    const __m128 t0z = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.minz), oz), iz);
    const __m128 t1z = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.maxz), oz), iz);
    const __m128 tnear = _mm_max_ps(_mm_max_ps(_mm_min_ps(t0x, t1x), _mm_min_ps(t0y, t1y)),
                                    _mm_max_ps(_mm_min_ps(t0z, t1z), tmin_ray));
    const __m128 tfar = _mm_min_ps(_mm_min_ps(_mm_max_ps(t0x, t1x), _mm_max_ps(t0y, t1y)),
                                   _mm_min_ps(_mm_max_ps(t0z, t1z), _mm_set1_ps(best)));
    const int mask = _mm_movemask_ps(_mm_cmple_ps(tnear, tfar)) & n.valid;
    if (!mask) continue;
    alignas(16) float tn[4];
    _mm_store_ps(tn, tnear);
    // Push the hit children farthest first, so the nearest is popped next.
    int lanes[4], count = 0;
    for (int k = 0; k < 4; ++k)
      if (mask & (1 << k)) lanes[count++] = k;
    for (int a = 1; a < count; ++a)
      for (int b2 = a; b2 > 0 && tn[lanes[b2]] > tn[lanes[b2 - 1]]; --b2) std::swap(lanes[b2], lanes[b2 - 1]);
    for (int k = 0; k < count && top < 128; ++k) {
      const int lane = lanes[k];
      stack[top++] = {n.child[lane], n.count[lane], tn[lane]};
    }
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
