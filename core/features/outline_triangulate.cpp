// OutlineBuilder, second half: the rings of a segment (outer ring with its
// holes bridged in) are ear-clipped into triangles, and the vertices lifted
// onto the segment's plane. The tracing and simplification are in outline.cpp.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/features/outline.h"
#include "core/features/outline_grid.h"

namespace facet::features {

int64_t OutlineBuilder::orient(int a, int b, int c) const {
  const Node &A = nodes_[size_t(a)], &B = nodes_[size_t(b)], &C = nodes_[size_t(c)];
  return int64_t(B.x - A.x) * (C.y - A.y) - int64_t(B.y - A.y) * (C.x - A.x);
}

// Whether the ring's interior at node a contains the direction towards p.
bool OutlineBuilder::locallyInside(int a, const Node& p) const {
  const Node &V = nodes_[size_t(a)], &A = nodes_[size_t(V.prev)], &B = nodes_[size_t(V.next)];
  const int64_t in = int64_t(V.x - A.x) * (p.y - A.y) - int64_t(V.y - A.y) * (p.x - A.x);
  const int64_t out = int64_t(B.x - V.x) * (p.y - V.y) - int64_t(B.y - V.y) * (p.x - V.x);
  return int64_t(V.x - A.x) * (B.y - V.y) - int64_t(V.y - A.y) * (B.x - V.x) >= 0 ? in > 0 && out > 0
                                                                                  : in > 0 || out > 0;
}

int OutlineBuilder::addRing(const std::vector<Eigen::Vector2i>& ring, uint32_t first_index) {
  const int start = int(nodes_.size()), n = int(ring.size());
  for (int i = 0; i < n; ++i) {
    Node node;
    node.x = ring[size_t(i)].x(),
    node.y = -ring[size_t(i)].y();  // y up: counter-clockwise on screen is positive
    node.index = first_index + uint32_t(i);
    node.prev = start + (i == 0 ? n - 1 : i - 1), node.next = start + (i + 1 == n ? 0 : i + 1);
    nodes_.push_back(node);
  }
  return start;
}

void OutlineBuilder::triangulate(SegmentOutline* o) {
  nodes_.clear(), hole_start_.clear();
  if (rings_[0].size() < 3) return;
  const int outer_start = addRing(rings_[0], 0);
  uint32_t next_index = uint32_t(rings_[0].size());
  for (size_t r = 1; r < ring_refs_.size(); ++r) {
    const int start = addRing(rings_[r], next_index);
    next_index += uint32_t(rings_[r].size());
    int right = start;  // the hole's bridge starts at its rightmost vertex
    for (int i = start; i < int(nodes_.size()); ++i)
      if (nodes_[size_t(i)].x > nodes_[size_t(right)].x) right = i;
    hole_start_.push_back(right);
  }
  // Rightmost hole first: the holes still to bridge then lie left of the
  // ray, which only meets the outer ring and the holes already bridged.
  std::sort(hole_start_.begin(), hole_start_.end(),
            [&](int a, int b) { return nodes_[size_t(a)].x > nodes_[size_t(b)].x; });
  for (size_t i = 0; i < nodes_.size(); ++i)
    nodes_[i].reflex = orient(nodes_[i].prev, int(i), nodes_[i].next) <= 0;
  for (const int h : hole_start_) bridgeHole(outer_start, h);
  earClip(outer_start, int(nodes_.size()), &o->triangles);
}

// Joins the hole whose rightmost vertex is m to the ring (Eberly's method):
// the ray from m to +x leaves the interior across the nearest edge going up;
// that edge's far end is visible from m unless reflex vertices lie in the
// triangle (m, hit, end), of which the one closest in angle to the ray is.
void OutlineBuilder::bridgeHole(int outer_start, int m) {
  const Node M = nodes_[size_t(m)];
  double hit_x = std::numeric_limits<double>::infinity();
  int p = -1;
  for (int a = outer_start, b = nodes_[size_t(a)].next;; a = b, b = nodes_[size_t(b)].next) {
    const Node &A = nodes_[size_t(a)], &B = nodes_[size_t(b)];
    if (A.y <= M.y && M.y <= B.y && A.y < B.y) {
      const double x = A.x + double(M.y - A.y) * double(B.x - A.x) / double(B.y - A.y);
      if (x >= M.x && x < hit_x) hit_x = x, p = M.y == A.y ? a : M.y == B.y ? b : (A.x > B.x ? a : b);
    }
    if (b == outer_start) break;
  }
  if (p < 0) return;  // the hole is not inside the ring (cannot happen): left filled
  if (nodes_[size_t(p)].x != hit_x || nodes_[size_t(p)].y != M.y) {
    struct Point {
      double x, y;
    };
    const Node& Pn = nodes_[size_t(p)];
    const Point Mp{double(M.x), double(M.y)}, I{hit_x, double(M.y)}, P{double(Pn.x), double(Pn.y)};
    auto side = [](const Point& u, const Point& v, const Point& w) {
      return (v.x - u.x) * (w.y - u.y) - (v.y - u.y) * (w.x - u.x);
    };
    const double sign = side(Mp, I, P) > 0 ? 1 : -1;
    double best_tan = std::numeric_limits<double>::infinity(), best_x = 0;
    for (int a = nodes_[size_t(outer_start)].next;; a = nodes_[size_t(a)].next) {
      const Node& Rn = nodes_[size_t(a)];
      const Point R{double(Rn.x), double(Rn.y)};
      if (Rn.reflex && R.x > Mp.x && !(R.x == P.x && R.y == P.y) && sign * side(Mp, I, R) >= 0 &&
          sign * side(I, P, R) >= 0 && sign * side(P, Mp, R) >= 0) {
        const double t = std::abs(R.y - Mp.y) / (R.x - Mp.x);
        if (t < best_tan || (t == best_tan && R.x < best_x)) best_tan = t, best_x = R.x, p = a;
      }
      if (a == outer_start) break;
    }
  }
  // A vertex met twice (an earlier bridge's end): take the occurrence whose
  // interior angle holds the bridge.
  for (int a = outer_start; !locallyInside(p, M); a = nodes_[size_t(a)].next) {
    if (a != p && nodes_[size_t(a)].x == nodes_[size_t(p)].x && nodes_[size_t(a)].y == nodes_[size_t(p)].y &&
        locallyInside(a, M))
      p = a;
    if (nodes_[size_t(a)].next == outer_start) break;
  }
  // Splice: ... p -> m -> (hole) -> m' -> p' -> (p's old next) ...
  const int p2 = int(nodes_.size()), m2 = p2 + 1;
  nodes_.push_back(nodes_[size_t(p)]);
  nodes_.push_back(nodes_[size_t(m)]);
  const int after_p = nodes_[size_t(p)].next, before_m = nodes_[size_t(m)].prev;
  nodes_[size_t(p)].next = m, nodes_[size_t(m)].prev = p;
  nodes_[size_t(m2)].prev = before_m, nodes_[size_t(before_m)].next = m2;
  nodes_[size_t(m2)].next = p2, nodes_[size_t(p2)].prev = m2;
  nodes_[size_t(p2)].next = after_p, nodes_[size_t(after_p)].prev = p2;
  for (const int v : {p, m, m2, p2})
    nodes_[size_t(v)].shared = true,
    nodes_[size_t(v)].reflex = orient(nodes_[size_t(v)].prev, v, nodes_[size_t(v)].next) <= 0;
}

void OutlineBuilder::earClip(int start, int count, std::vector<uint32_t>* triangles) {
  std::vector<Node>& N = nodes_;
  // Each vertex's turn (and so whether it is reflex) changes only when a
  // neighbour is unlinked: it is recomputed then, not at every look.
  auto setTurn = [&](int v) {
    Node& V = N[size_t(v)];
    V.turn = orient(V.prev, v, V.next), V.reflex = V.turn <= 0;
  };
  auto unlink = [&](int v) {
    const int p = N[size_t(v)].prev, q = N[size_t(v)].next;
    N[size_t(v)].live = false;
    N[size_t(p)].next = q, N[size_t(q)].prev = p;
    setTurn(p), setTurn(q);
  };
  auto emit = [&](int a, int b, int c) {
    triangles->insert(triangles->end(), {N[size_t(a)].index, N[size_t(b)].index, N[size_t(c)].index});
  };
  int n = count, cur = start;
  // Collinear vertices and zero-width spikes never make an ear; they are
  // dropped (the region is unchanged), here and whenever clipping makes one.
  // Returns a surviving vertex next to the last one dropped.
  auto dropDegenerate = [&](int v) {
    if (!N[size_t(v)].live) return cur;  // dropped by an earlier call
    while (n > 2) {
      if (N[size_t(v)].turn == 0) {
        const int pv = N[size_t(v)].prev;
        unlink(v), --n;
        if (cur == v) cur = pv;
        v = pv;  // its turn changed, and so did the next one's
      } else if (N[size_t(N[size_t(v)].next)].turn == 0) {
        v = N[size_t(v)].next;
      } else {
        break;
      }
    }
    return v;
  };
  for (int i = 0, v = start; i < n; ++i, v = N[size_t(v)].next) setTurn(v);
  for (int i = 0, v = start; i < count && n > 2; ++i) v = N[size_t(dropDegenerate(v))].next;
  if (n < 3) return;
  // The vertices that can block an ear, in a grid (about one per cell), so
  // that an ear test looks at the few near its triangle: the reflex ones (a
  // convex vertex never turns reflex while ears are cut) and bridges' ends.
  // Their positions are copied into the cells' order, so that the test
  // reads them in sequence.
  blockers_.clear();
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = std::numeric_limits<int>::min(), y1 = x1;
  for (int i = 0, v = cur; i < n; ++i, v = N[size_t(v)].next) {
    const Node& V = N[size_t(v)];
    x0 = std::min(x0, V.x), x1 = std::max(x1, V.x), y0 = std::min(y0, V.y), y1 = std::max(y1, V.y);
    if (V.reflex || V.shared) blockers_.push_back({V.x, V.y, v});
  }
  const int B = int(blockers_.size());
  grid_.reset(x0, y0, x1, y1, std::sqrt((double(x1) - x0 + 1) * (double(y1) - y0 + 1) / std::max(B, 1)));
  grid_.build(B, [&](int i, int* cx0, int* cx1, int* cy0, int* cy1) {
    *cx0 = *cx1 = grid_.cellX(blockers_[size_t(i)].x);
    *cy0 = *cy1 = grid_.cellY(blockers_[size_t(i)].y);
  });
  binned_.resize(size_t(B));
  for (int k = 0; k < B; ++k) binned_[size_t(k)] = blockers_[size_t(grid_.items[size_t(k)])];
  auto isEar = [&](int b) {
    const int a = N[size_t(b)].prev, c = N[size_t(b)].next;
    if (N[size_t(b)].turn <= 0) return false;
    const Node &A = N[size_t(a)], &Bn = N[size_t(b)], &C = N[size_t(c)];
    const int bx0 = std::min({A.x, Bn.x, C.x}), bx1 = std::max({A.x, Bn.x, C.x});
    const int by0 = std::min({A.y, Bn.y, C.y}), by1 = std::max({A.y, Bn.y, C.y});
    const int cx0 = grid_.cellX(bx0), cx1 = grid_.cellX(bx1);
    for (int cy = grid_.cellY(by0), cy1 = grid_.cellY(by1); cy <= cy1; ++cy)
      for (int k = grid_.start[size_t(cy) * size_t(grid_.nx) + size_t(cx0)],
               k1 = grid_.start[size_t(cy) * size_t(grid_.nx) + size_t(cx1) + 1];
           k < k1; ++k) {
        const Blocker& q = binned_[size_t(k)];
        if ((q.x < bx0) | (q.x > bx1) | (q.y < by0) | (q.y > by1)) continue;  // one branch, not four
        const int p = q.node;
        const Node& P = N[size_t(p)];
        if (!P.live || p == a || p == b || p == c) continue;
        // A copy of one of its corners (a bridge's end) only blocks the ear
        // when one of its edges leaves that corner into the triangle.
        const int corner = P.x == A.x && P.y == A.y     ? a
                           : P.x == Bn.x && P.y == Bn.y ? b
                           : P.x == C.x && P.y == C.y   ? c
                                                        : -1;
        if (corner >= 0) {
          const int y = corner == a ? b : corner == b ? c : a, z = corner == a ? c : corner == b ? a : b;
          for (const int w : {P.prev, P.next})
            if (orient(corner, y, w) > 0 && orient(z, corner, w) > 0) return false;
        } else if (P.reflex && orient(a, b, p) >= 0 && orient(b, c, p) >= 0 && orient(c, a, p) >= 0) {
          return false;  // a vertex in or on the triangle (only reflex ones can be, in a simple ring)
        }
      }
    return true;
  };
  for (int stall = 0; n > 3;) {
    const int a = N[size_t(cur)].prev, c = N[size_t(cur)].next;
    const bool ear = isEar(cur);
    if (!ear && ++stall < n) {
      cur = c;
      continue;
    }
    // An ear, or a full turn without one (cannot happen for simple disjoint
    // rings): cut the vertex anyway, so that the loop ends, emitting its
    // triangle only if convex so that the winding stays consistent.
    if (ear || N[size_t(cur)].turn > 0) emit(a, cur, c);
    unlink(cur), --n, stall = 0;
    cur = N[size_t(c)].next;  // one further on: restarting at c would fan slivers round a
    dropDegenerate(a), dropDegenerate(c);
  }
  if (n == 3 && N[size_t(cur)].turn > 0) emit(N[size_t(cur)].prev, cur, N[size_t(cur)].next);
}

void OutlineBuilder::lift(const PlaneSegment& plane, SegmentOutline* o) const {
  const Eigen::Vector3d& n = plane.n_camera;
  auto liftOne = [&](const Eigen::Vector2f& px) {
    const Eigen::Vector3d ray((px.x() - K_.cx) / K_.fx, (px.y() - K_.cy) / K_.fy, 1.0);
    double z = plane.rho_m / n.dot(ray);                         // the ray's depth at the plane (ray.z = 1)
    if (!(z > 0) || z > opt_.max_depth_m) z = opt_.max_depth_m;  // grazing, parallel (inf / NaN) or behind
    o->vertices_camera_m.push_back((z * ray).cast<float>());
  };
  for (const Eigen::Vector2f& px : o->outer_px) liftOne(px);
  for (const auto& hole : o->holes_px)
    for (const Eigen::Vector2f& px : hole) liftOne(px);
  const auto& V = o->vertices_camera_m;
  for (size_t t = 0; t + 2 < o->triangles.size(); t += 3) {
    const Eigen::Vector3d a = V[o->triangles[t]].cast<double>(), b = V[o->triangles[t + 1]].cast<double>(),
                          c = V[o->triangles[t + 2]].cast<double>();
    o->area_m2 += 0.5 * (b - a).cross(c - a).norm();
  }
}

}  // namespace facet::features
