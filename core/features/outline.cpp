#include "core/features/outline.h"

#include "core/features/outline_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace facet::features {

namespace {

int64_t cross(const Eigen::Vector2i& p, const Eigen::Vector2i& q) {
  return int64_t(p.x()) * q.y() - int64_t(q.x()) * p.y();
}

int64_t orient2(const Eigen::Vector2i& a, const Eigen::Vector2i& b, const Eigen::Vector2i& c) {
  return int64_t(b.x() - a.x()) * (c.y() - a.y()) - int64_t(b.y() - a.y()) * (c.x() - a.x());
}

// Whether the closed segments p-q and r-s have a point in common (exact).
bool segmentsTouch(const Eigen::Vector2i& p, const Eigen::Vector2i& q, const Eigen::Vector2i& r,
                   const Eigen::Vector2i& s) {
  const int64_t d1 = orient2(r, s, p), d2 = orient2(r, s, q), d3 = orient2(p, q, r), d4 = orient2(p, q, s);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto within = [](const Eigen::Vector2i& a, const Eigen::Vector2i& b, const Eigen::Vector2i& x) {
    return (x.array() >= a.cwiseMin(b).array()).all() && (x.array() <= a.cwiseMax(b).array()).all();
  };
  return (d1 == 0 && within(r, s, p)) || (d2 == 0 && within(r, s, q)) || (d3 == 0 && within(p, q, r)) ||
         (d4 == 0 && within(p, q, s));
}

}  // namespace

void OutlineOptions::Check() const {
  if (!(simplify_px >= 0) || !std::isfinite(simplify_px))
    throw std::invalid_argument("OutlineOptions: simplify_px must be finite and >= 0, got " +
                                std::to_string(simplify_px));
  if (min_hole_px < 0)
    throw std::invalid_argument("OutlineOptions: min_hole_px must be >= 0, got " +
                                std::to_string(min_hole_px));
  if (!(max_depth_m > 0) || !std::isfinite(max_depth_m))
    throw std::invalid_argument("OutlineOptions: max_depth_m must be finite and > 0, got " +
                                std::to_string(max_depth_m));
}

OutlineBuilder::OutlineBuilder(const PinholeIntrinsics& K, const OutlineOptions& options)
    : K_(K), opt_(options) {
  opt_.Check();
  if (K.width <= 0 || K.height <= 0 || !(K.fx > 0) || !(K.fy > 0) || !std::isfinite(K.fx) ||
      !std::isfinite(K.fy) || !std::isfinite(K.cx) || !std::isfinite(K.cy))
    throw std::invalid_argument("OutlineBuilder: intrinsics cannot describe a camera (" +
                                std::to_string(K.width) + " x " + std::to_string(K.height) + ", fx " +
                                std::to_string(K.fx) + ", fy " + std::to_string(K.fy) + ")");
}

void OutlineBuilder::run(const PlaneSegmentation& seg, std::vector<SegmentOutline>* out) {
  if (!out) throw std::invalid_argument("OutlineBuilder::run: null output");
  out->resize(seg.segments.size());
  if (seg.segments.empty()) return;
  if (seg.labels.type() != CV_32SC1 || seg.labels.cols != K_.width || seg.labels.rows != K_.height)
    throw std::invalid_argument("OutlineBuilder::run: labels must be CV_32SC1 of the camera's " +
                                std::to_string(K_.width) + " x " + std::to_string(K_.height) + ", got " +
                                std::to_string(seg.labels.cols) + " x " + std::to_string(seg.labels.rows) +
                                (seg.labels.type() == CV_32SC1 ? "" : " of another type"));
  // One raster pass traces the loops of every segment at once (per-segment
  // masks of the bounding boxes cost more than the tracing: the boxes of
  // ragged segments overlap, ~1.7 frames of pixels in all). Labels are
  // narrowed to bytes (the image fits in L2), 255 segments per pass.
  const int S = int(seg.segments.size());
  for (int base = 0; base < S; base += kBatch) {
    const int n = std::min(S - base, kBatch);
    fillLabels(seg.labels, base, n);
    traceLoops(n);
    for (int s = 0; s < n; ++s) buildOne(seg, base + s, s, &(*out)[size_t(base + s)]);
  }
}

void OutlineBuilder::buildOne(const PlaneSegmentation& seg, int s, int local, SegmentOutline* o) {
  o->outer_px.clear(), o->vertices_camera_m.clear(), o->triangles.clear();
  o->area_m2 = 0, o->components = 0, o->component_pixels = 0;
  const SegmentLoops& sl = seg_loops_[size_t(local)];
  if (sl.components == 0) {
    o->holes_px.clear();
    return;
  }
  o->components = sl.components;
  o->component_pixels = int(components_[size_t(sl.best)].pixels);

  // The chosen component's outer loop (traced before its holes, in raster
  // order), then its holes big enough to keep.
  ring_refs_.clear();
  for (int c = sl.first; c < sl.first + sl.count; ++c) {
    const Loop& l = loops_[size_t(chosen_[size_t(c)])];
    simplifyRing(l.first, l.count);
    if (!l.hole || keptArea2(l.first, l.count) > 0) ring_refs_.push_back({l.first, l.count});  // else filled
  }
  fixCrossings();
  const size_t rings = ring_refs_.size();
  if (rings_.size() < rings) rings_.resize(rings);
  o->holes_px.resize(rings - 1);
  for (size_t r = 0; r < rings; ++r) {
    std::vector<Eigen::Vector2i>& ring = rings_[r];
    std::vector<Eigen::Vector2f>& px = r == 0 ? o->outer_px : o->holes_px[r - 1];
    ring.clear(), px.clear();
    for (int i = ring_refs_[r].first, end = i + ring_refs_[r].count; i < end; ++i)
      if (keep_[size_t(i)]) {
        const Eigen::Vector2i& g = loop_pts_[size_t(i)];
        ring.push_back(g);
        px.emplace_back(float(g.x()) / kScale - 0.5f,
                        float(g.y()) / kScale - 0.5f);  // pixel centres at integers
      }
  }
  triangulate(o);
  lift(seg.segments[size_t(s)], o);
}

// Twice the shoelace sum of a loop's kept vertices (0 when fewer than 3).
int64_t OutlineBuilder::keptArea2(int first, int count) const {
  int64_t a = 0;
  int kept = 0, prev = first;  // vertex 0 is always kept
  for (int i = first + 1; i <= first + count; ++i) {
    const int k = i == first + count ? first : i;
    if (!keep_[size_t(k)]) continue;
    a += cross(loop_pts_[size_t(prev)], loop_pts_[size_t(k)]);
    prev = k, ++kept;
  }
  return kept < 3 ? 0 : a;
}

void OutlineBuilder::simplifyRing(int first, int count) {
  const Eigen::Vector2i* p = loop_pts_.data() + first;
  int64_t exact = cross(p[count - 1], p[0]);  // (no modulo per vertex: a division is slow)
  for (int i = 0; i + 1 < count; ++i) exact += cross(p[i], p[i + 1]);
  sleeve_pts_.resize(size_t(count) + 1);
  for (int i = 0; i < count; ++i) sleeve_pts_[size_t(i)] = p[i].cast<double>();
  sleeve_pts_[size_t(count)] = sleeve_pts_[0];
  // Halve the tolerance while the area changes by more than 3 % (thin or
  // small rings); below a third of a pixel keep the staircase.
  for (double tol = opt_.simplify_px * kScale; tol >= 0.3 * kScale; tol *= 0.5) {
    simplifySleeve(first, count, tol);
    const int64_t a = keptArea2(first, count);
    if (a != 0 && (a > 0) == (exact > 0) && std::abs(double(a - exact)) <= 0.03 * std::abs(double(exact)))
      return;
  }
  std::fill_n(keep_.begin() + first, count, uint8_t(1));
}

// Greedy sleeve fitting (linear time; Douglas-Peucker's log factor made it
// the slowest step): from each kept vertex a the run goes on while some
// direction from a passes within tol of every vertex since a, and the last
// vertex lying in such a direction is kept next. The directions form a cone,
// cut by the wedge of each vertex farther than tol (the vertex's direction
// turned by +- asin(tol / r), without trigonometry). Sets keep_ of the loop.
// The ring's vertices are read as doubles from sleeve_pts_ (with vertex 0
// again at the end: no conversion or wrap in the loop).
void OutlineBuilder::simplifySleeve(int first, int count, double tol) {
  std::fill_n(keep_.begin() + first, count, uint8_t(0));
  keep_[size_t(first)] = 1;
  const Eigen::Vector2d* p = sleeve_pts_.data();
  const double tol2 = tol * tol;
  for (int s = 0;;) {
    const double ax = p[s].x(), ay = p[s].y();
    // Until a vertex farther than tol, any direction passes within tol of all.
    int i = s + 1;
    while (i <= count && (p[i].x() - ax) * (p[i].x() - ax) + (p[i].y() - ay) * (p[i].y() - ay) <= tol2) ++i;
    int last = std::min(i, count);
    if (i <= count) {
      // v turned by +- asin(tol / r), times r^2 (only directions matter).
      double vx = p[i].x() - ax, vy = p[i].y() - ay;
      double cs = std::sqrt(vx * vx + vy * vy - tol2), sn = tol;
      double lx = vx * cs - vy * sn, ly = vx * sn + vy * cs;  // the cone's left (cross > 0) side
      double rx = vx * cs + vy * sn, ry = vy * cs - vx * sn;  // and right side
      for (++i; i <= count; ++i) {
        vx = p[i].x() - ax, vy = p[i].y() - ay;
        if (rx * vy - ry * vx >= 0 && vx * ly - vy * lx >= 0) last = i;
        const double r2 = vx * vx + vy * vy;
        if (r2 <= tol2) continue;
        cs = std::sqrt(r2 - tol2);
        const double wlx = vx * cs - vy * sn, wly = vx * sn + vy * cs;  // turned left
        const double wrx = vx * cs + vy * sn, wry = vy * cs - vx * sn;  // and right
        if (vx * (lx + rx) + vy * (ly + ry) <= 0) break;  // facing away from the cone: the ring turned back
        if (lx * wly - ly * wlx < 0) lx = wlx, ly = wly;
        if (rx * wry - ry * wrx > 0) rx = wrx, ry = wry;
        if (rx * ly - ry * lx < 0) break;  // empty
      }
    }
    if (last >= count) return;  // the run closes the ring
    keep_[size_t(first + last)] = 1;
    s = last;
  }
}

// The dropped vertex of an edge farthest from its line, -1 when none.
int OutlineBuilder::farthest(const Edge& e) const {
  const Eigen::Vector2i* pts = loop_pts_.data() + ring_refs_[size_t(e.ring)].first;
  const int64_t dx = e.b.x() - e.a.x(), dy = e.b.y() - e.a.y();
  int64_t worst = -1;
  int k = -1;
  for (int t = e.i0 + 1; t < e.i1; ++t) {
    const int64_t c = std::abs(dx * (pts[t].y() - e.a.y()) - dy * (pts[t].x() - e.a.x()));
    if (c > worst) worst = c, k = t;
  }
  return k;
}

// Simplification keeps every vertex within the tolerance but may make a ring
// cross itself or another (across a narrow neck, a thin wall between a hole
// and the outline), which no triangulation covers. Edges touching an edge
// other than their neighbours are split at their farthest dropped vertex
// until none touch: the exact rings never do, so neither do two edges that
// each stand for a single crack, and only pairs with a simplified edge are
// tested.
void OutlineBuilder::fixCrossings() {
  for (int round = 0; round < 64; ++round) {
    edges_.clear(), exact_edges_.clear();
    for (size_t r = 0; r < ring_refs_.size(); ++r) {
      const int first = ring_refs_[r].first, count = ring_refs_[r].count;
      const uint8_t* keep = keep_.data() + first;
      const Eigen::Vector2i* pts = loop_pts_.data() + first;
      for (int i = 1, prev = 0; i <= count; ++i) {  // vertex 0 is always kept
        if (i < count && !keep[i]) continue;
        (i - prev > 1 ? edges_ : exact_edges_)
            .push_back({pts[prev], pts[i == count ? 0 : i], int(r), prev, i});
        prev = i;
      }
    }
    const int simplified = int(edges_.size());
    edges_.insert(edges_.end(), exact_edges_.begin(), exact_edges_.end());
    const int E = int(edges_.size());
    if (E < 4) return;
    boxes_.resize(size_t(E));
    Box all{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), std::numeric_limits<int>::min(),
            std::numeric_limits<int>::min()};
    int64_t extent = 0;
    for (int i = 0; i < E; ++i) {
      const Edge& e = edges_[size_t(i)];
      Box& b = boxes_[size_t(i)];
      b = {std::min(e.a.x(), e.b.x()), std::min(e.a.y(), e.b.y()), std::max(e.a.x(), e.b.x()),
           std::max(e.a.y(), e.b.y())};
      all = {std::min(all.x0, b.x0), std::min(all.y0, b.y0), std::max(all.x1, b.x1), std::max(all.y1, b.y1)};
      extent += std::max(b.x1 - b.x0, b.y1 - b.y0);
    }
    // Edges in a uniform grid, cells about as large as an edge and as many as edges.
    const double area = double(all.x1 - all.x0 + 1) * double(all.y1 - all.y0 + 1);
    grid_.reset(all.x0, all.y0, all.x1, all.y1,
                std::max({double(kScale), double(extent) / E, std::sqrt(area / E)}));
    grid_.build(E, [&](int i, int* cx0, int* cx1, int* cy0, int* cy1) {
      const Box& b = boxes_[size_t(i)];
      *cx0 = grid_.cellX(b.x0), *cx1 = grid_.cellX(b.x1), *cy0 = grid_.cellY(b.y0), *cy1 = grid_.cellY(b.y1);
    });
    split_.assign(size_t(E), 0);
    bool any = false;
    for (int cy = 0; cy < grid_.ny; ++cy)
      for (int cx = 0; cx < grid_.nx; ++cx) {
        const size_t c = size_t(cy) * size_t(grid_.nx) + size_t(cx);
        const int end = grid_.start[c + 1];
        for (int k = grid_.start[c]; k < end; ++k) {
          const int i = grid_.items[size_t(k)];
          if (i >= simplified) break;  // the rest of the cell: exact edges (items are in edge order)
          const Box bi = boxes_[size_t(i)];
          for (int l = k + 1; l < end; ++l) {
            const int j = grid_.items[size_t(l)];
            const Box& bj = boxes_[size_t(j)];
            if ((bi.x0 > bj.x1) | (bj.x0 > bi.x1) | (bi.y0 > bj.y1) |
                    (bj.y0 > bi.y1) ||  // one branch, not four
                (split_[size_t(i)] && split_[size_t(j)]))
              continue;
            // Each pair once: in the cell of the corner of their boxes' overlap.
            if (grid_.cellX(std::max(bi.x0, bj.x0)) != cx || grid_.cellY(std::max(bi.y0, bj.y0)) != cy)
              continue;
            const Edge &e = edges_[size_t(i)], &f = edges_[size_t(j)];
            if (e.ring == f.ring) {  // neighbours (the last edge ends at vertex count, i.e. 0)?
              const int n = ring_refs_[size_t(e.ring)].count;
              if ((e.i1 == n ? 0 : e.i1) == f.i0 || (f.i1 == n ? 0 : f.i1) == e.i0) continue;
            }
            if (segmentsTouch(e.a, e.b, f.a, f.b)) split_[size_t(i)] = split_[size_t(j)] = 1, any = true;
          }
        }
      }
    if (!any) return dropStrayHoles();
    bool split = false;
    for (int i = 0; i < simplified; ++i)  // exact edges have no vertex to split at
      if (split_[size_t(i)]) {
        const Edge& e = edges_[size_t(i)];
        const int k = farthest(e);
        if (k >= 0) keep_[size_t(ring_refs_[size_t(e.ring)].first + k)] = 1, split = true;
      }
    if (!split) break;
  }
  for (const RingRef& r : ring_refs_)
    std::fill_n(keep_.begin() + r.first, r.count, uint8_t(1));  // not reached
}

// Whether p is inside the polygon of a ring's kept vertices (p on no edge).
bool OutlineBuilder::insideRing(const RingRef& r, const Eigen::Vector2i& p) const {
  bool inside = false;
  for (int i = 1, prev = 0; i <= r.count; ++i) {
    const int k = i == r.count ? 0 : i;
    if (!keep_[size_t(r.first + k)]) continue;
    const Eigen::Vector2i &a = loop_pts_[size_t(r.first + prev)], &b = loop_pts_[size_t(r.first + k)];
    if ((a.y() > p.y()) != (b.y() > p.y()) && (orient2(a, b, p) > 0) == (b.y() > a.y())) inside = !inside;
    prev = k;
  }
  return inside;
}

// Without crossings, the simplified outline may still pass round a hole near
// it (which is then outside the outline, and excluded anyway), or one hole
// round another: such holes are dropped.
void OutlineBuilder::dropStrayHoles() {
  stray_.assign(ring_refs_.size(), 0);
  for (size_t h = 1; h < ring_refs_.size(); ++h) {
    const Eigen::Vector2i& p = loop_pts_[size_t(ring_refs_[h].first)];  // vertex 0 is always kept
    stray_[h] = !insideRing(ring_refs_[0], p);
    for (size_t g = 1; g < ring_refs_.size() && !stray_[h]; ++g)
      stray_[h] = g != h && insideRing(ring_refs_[g], p);
  }
  size_t kept = 1;
  for (size_t h = 1; h < ring_refs_.size(); ++h)
    if (!stray_[h]) ring_refs_[kept++] = ring_refs_[h];
  ring_refs_.resize(kept);
}

}  // namespace facet::features
