// A bounding volume hierarchy over the scene's triangles and exact
// ray-triangle intersection (Moller-Trumbore). Built once per scene; queries
// are const and thread-safe, allocation-free.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/synth/scene.h"

namespace facet::synth {

struct Hit {
  float t = 0;        // distance along the (unit) ray direction, metres
  int triangle = -1;  // -1: no hit
  int surface = -1;
};

class Bvh {
 public:
  explicit Bvh(const std::vector<Triangle>& triangles);
  // Nearest hit with t in (t_min, t_max); `surface` left -1 when nothing is hit.
  // `hint` is a triangle likely to be hit (the neighbouring pixel's): tested
  // first, it bounds the search and lets the traversal skip most boxes.
  Hit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_min = 1e-4f,
                float t_max = 1e30f, int hint = -1) const;
  // True when anything lies in (t_min, t_max) (for shadow rays; stops early).
  // `*hint` (in/out) is the last occluder found for similar rays.
  bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_min,
                float t_max, int* hint = nullptr) const;
  size_t nodeCount() const { return nodes4_.size(); }

 private:
  struct Node {
    Eigen::Vector3f lo, hi;
    int first;   // leaf: first index into order_; inner: right child
    int count;   // leaf: triangle count (> 0); inner: 0
    int axis;    // inner: the split axis (children ordered along it)
  };
  // The binary SAH tree is collapsed into a 4-wide tree whose child boxes
  // are tested together with SSE: fewer, cheaper steps per ray.
  struct Node4 {
    alignas(16) float minx[4], miny[4], minz[4], maxx[4], maxy[4], maxz[4];
    int child[4];  // inner: node index; leaf: first index into order_
    int count[4];  // leaf: triangle count; inner: 0
    int valid;     // bit mask of the lanes in use
  };
  int collapse(int binary_node);
  struct Tri {  // pre-baked for intersection
    Eigen::Vector3f a, e1, e2;
    int surface;
  };
  int build(int begin, int end, int depth);
  // Moller-Trumbore; the distance when the ray hits triangle i inside (t_min, t_max).
  bool hitTriangle(int i, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max,
                   float* t) const;
  template <bool kAny>
  bool traverse(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max, Hit* hit) const;

  std::vector<Tri> tris_;
  std::vector<int> order_;
  std::vector<Node> nodes_;  // binary tree, build time only
  std::vector<Node4> nodes4_;
  std::vector<Eigen::Vector3f> centroid_, lo_, hi_;  // build-time only
};

}  // namespace facet::synth
