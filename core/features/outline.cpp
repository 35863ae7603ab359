#include "core/features/outline.h"

#include "core/features/outline_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/core/hal/intrin.hpp>
#include <stdexcept>
#include <string>

namespace facet::features {

namespace {

// Ring vertices are image pixel corners (u + 0.5, v + 0.5) times this, so
// that a corner where two diagonal pixels touch can be moved 1 / kScale px
// into the background on each of its two passes (ear clipping of rings that
// touch is fragile) while every coordinate stays an integer.
constexpr int kScale = 32;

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

// The crack follower's rule: heading x (pixel ahead-left is the segment's |
// pixel ahead-right is << 1) -> next heading, and the move of the corner
// there (in 1 / kScale px) when it is a diagonal saddle (the pixel
// behind-left is the segment's and behind-right not, by construction). Turn
// right when the pixel ahead-right is the segment's (also at a saddle, which
// keeps diagonal neighbours in one 8-connected component), go straight when
// only the one ahead-left is, else turn left. A saddle corner is passed
// twice: it moves back and towards the inside of the right turn (into the
// background quadrant there).
struct Turn {
  int8_t next, dx, dy;
};
struct TurnTable {
  Turn t[4][4];
};
constexpr TurnTable makeTurnTable() {
  constexpr int step[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};  // headings 0 east, 1 south, 2 west, 3 north
  TurnTable table{};
  for (int h = 0; h < 4; ++h)
    for (int c = 0; c < 4; ++c) {
      const bool left = c & 1, right = c & 2, saddle = right && !left;
      const int nh = right ? (h + 1) & 3 : left ? h : (h + 3) & 3;
      table.t[h][c] = {int8_t(nh), int8_t(saddle ? step[nh][0] - step[h][0] : 0),
                       int8_t(saddle ? step[nh][1] - step[h][1] : 0)};
    }
  return table;
}
constexpr TurnTable kTurn = makeTurnTable();

// One row of the mask: 255 where the label is s, 16 at a time.
void maskRow(const int32_t* __restrict labels, uint8_t* __restrict mask, int n, int32_t s) {
  int i = 0;
#if CV_SIMD128
  const cv::v_int32x4 vs = cv::v_setall_s32(s);
  for (; i + 16 <= n; i += 16) {
    const cv::v_int16x8 lo = cv::v_pack(cv::v_load(labels + i) == vs, cv::v_load(labels + i + 4) == vs);
    const cv::v_int16x8 hi = cv::v_pack(cv::v_load(labels + i + 8) == vs, cv::v_load(labels + i + 12) == vs);
    cv::v_store(reinterpret_cast<schar*>(mask + i), cv::v_pack(lo, hi));  // all-ones lanes saturate to 0xff
  }
#endif
  for (; i < n; ++i) mask[i] = labels[i] == s ? 255 : 0;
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
  for (size_t s = 0; s < seg.segments.size(); ++s) buildOne(seg, int(s), &(*out)[s]);
}

void OutlineBuilder::buildOne(const PlaneSegmentation& seg, int s, SegmentOutline* o) {
  o->outer_px.clear(), o->vertices_camera_m.clear(), o->triangles.clear();
  o->area_m2 = 0, o->components = 0, o->component_pixels = 0;
  const PlaneSegment& plane = seg.segments[size_t(s)];
  const Eigen::Vector4i& bb = plane.bbox_px;
  const int u0 = std::max(bb[0], 0), v0 = std::max(bb[1], 0);
  const int u1 = std::min(bb[2], K_.width - 1), v1 = std::min(bb[3], K_.height - 1);
  int64_t count = -1;
  auto trace = [&](int a0, int b0, int a1, int b1) {
    fillMask(seg.labels, s, a0, b0, a1, b1);
    traceLoops();
    count = std::accumulate(component_area_.begin(), component_area_.end(), int64_t(0));
  };
  if (u0 <= u1 && v0 <= v1) trace(u0, v0, u1, v1);
  // A bbox missing some of the segment's pixels (or a stale pixel_count):
  // search the whole image rather than silently cut the outline.
  if (count != plane.pixel_count && (u0 != 0 || v0 != 0 || u1 != K_.width - 1 || v1 != K_.height - 1))
    trace(0, 0, K_.width - 1, K_.height - 1);
  if (count == 0) {
    o->holes_px.clear();
    return;
  }
  o->components = int(component_area_.size());
  const int best =
      int(std::max_element(component_area_.begin(), component_area_.end()) - component_area_.begin());
  o->component_pixels = int(component_area_[size_t(best)]);

  // The chosen component's outer loop (traced before its holes, in raster
  // order), then its holes big enough to keep.
  keep_.resize(size_t(pts_used_));
  ring_refs_.clear();
  for (const Loop& l : loops_)
    if (l.component == best && (!l.hole || l.area2 / 2 >= opt_.min_hole_px)) {
      simplifyRing(l.first, l.count);
      if (!l.hole || keptArea2(l.first, l.count) > 0)
        ring_refs_.push_back({l.first, l.count});  // else filled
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
  lift(plane, o);
}

void OutlineBuilder::fillMask(const cv::Mat& labels, int s, int u0, int v0, int u1, int v1) {
  const int bw = u1 - u0 + 1, bh = v1 - v0 + 1;
  mask_w_ = bw + 2, mask_h_ = bh + 2, mask_u0_ = u0, mask_v0_ = v0;
  const size_t n = size_t(mask_w_) * size_t(mask_h_);
  if (mask_.size() < n) mask_.resize(n), crack_loop_.resize(n + 1, 0);  // + traceLoop()'s scratch slot
  // One pixel of background round the box, so that tracing never leaves it.
  std::fill_n(mask_.begin(), mask_w_, uint8_t(0));
  std::fill_n(mask_.begin() + ptrdiff_t(n - size_t(mask_w_)), mask_w_, uint8_t(0));
  for (int j = 0; j < bh; ++j) {
    uint8_t* m = mask_.data() + size_t(j + 1) * size_t(mask_w_);
    m[0] = m[bw + 1] = 0;
    maskRow(labels.ptr<int32_t>(v0 + j) + u0, m + 1, bw, s);
  }
}

void OutlineBuilder::traceLoops() {
  loops_.clear(), component_area_.clear();
  pts_used_ = 0;
  const int W = mask_w_;
  if (next_loop_id_ > 0x7fffffffu - uint32_t(mask_w_) * uint32_t(mask_h_)) {  // ids about to wrap
    std::fill(crack_loop_.begin(), crack_loop_.end(), 0u);
    next_loop_id_ = 1;
  }
  loop_base_ = next_loop_id_;
  for (int j = 1; j + 1 < mask_h_; ++j) {
    const uint8_t* m = mask_.data() + size_t(j) * size_t(W);
    int last_loop = -1;            // loop of the last crack crossed on this row
    for (int x = 1; x < W; ++x) {  // the crack between pixels x - 1 and x
#if CV_SIMD128
      if (x + 16 <= W) {  // jump over 16 pixels without a transition, or to the first
        const int d = cv::v_signmask(cv::v_load(m + x - 1) != cv::v_load(m + x));
        if (d == 0) {
          x += 15;
          continue;
        }
        x += __builtin_ctz(unsigned(d));
      }
#endif
      if (m[x - 1] == m[x]) continue;
      const uint32_t id = crack_loop_[size_t(j) * size_t(W) + size_t(x)];
      if (id >= loop_base_) {
        last_loop = int(id - loop_base_);
      } else if (m[x]) {
        // Entering the segment across an untraced crack: the top-left pixel
        // of a new component, so this is its outer loop.
        component_area_.push_back(0);
        last_loop = traceLoop(x, j, 1, false, int(component_area_.size()) - 1);
      } else {
        // Leaving it: a new hole, of the component whose boundary was
        // crossed to enter this run of pixels.
        last_loop = traceLoop(x, j + 1, 3, true, loops_[size_t(last_loop)].component);
      }
      // Each vertical crack is crossed here once: its shoelace term, + x
      // going south, - x going north (the horizontal ones add up to the same).
      loops_[size_t(last_loop)].area2 += m[x] ? 2 * x : -2 * x;
    }
  }
  // Outer loops have area2 < 0 and holes > 0: this adds the pixels inside an
  // outer loop and removes those inside a hole.
  for (const Loop& l : loops_) component_area_[size_t(l.component)] -= l.area2 / 2;
}

// Follows the cracks with the segment on the left (as seen on screen) from
// corner (x, y) of the padded mask, heading 0 east, 1 south, 2 west, 3 north.
// The loop is written without data-dependent branches (turns are too
// irregular to predict): every step stores a corner, kept when it turns.
int OutlineBuilder::traceLoop(int x, int y, int heading, bool hole, int component) {
  const int W = mask_w_;
  const uint8_t* m = mask_.data();
  const int id = int(loops_.size());
  const uint32_t gid = loop_base_ + uint32_t(id);
  const int first = pts_used_;
  // Per heading, with k the pixel south-east of the corner: the step of k,
  // and the pixels ahead-left and ahead-right of the corner reached. A
  // vertical crack is recorded by the pixel east of it (horizontal steps
  // write a scratch slot instead).
  const ptrdiff_t step_k[4] = {1, W, -1, -W};
  const ptrdiff_t ahead_left[4] = {-W, 0, -1, -W - 1}, ahead_right[4] = {0, -1, -W - 1, -W};
  const int step_x[4] = {kScale, 0, -kScale, 0}, step_y[4] = {0, kScale, 0, -kScale};
  uint32_t scratch = 0;
  const ptrdiff_t k0 = ptrdiff_t(y) * W + x;
  ptrdiff_t k = k0;
  int h = heading, n = first;
  // Image corner coordinates times kScale: mask corner (x, y) is image corner (x + u0 - 1, y + v0 - 1).
  int gx = (x + mask_u0_ - 1) * kScale, gy = (y + mask_v0_ - 1) * kScale;
  do {
    if (size_t(n) >= loop_pts_.size()) loop_pts_.resize(2 * loop_pts_.size() + 1024);
    *(h & 1 ? &crack_loop_[size_t(h == 1 ? k : k - W)] : &scratch) = gid;
    gx += step_x[h], gy += step_y[h], k += step_k[h];
    const Turn turn = kTurn.t[h][(m[k + ahead_left[h]] & 1) | (m[k + ahead_right[h]] & 2)];  // bytes 0 / 255
    loop_pts_[size_t(n)] = Eigen::Vector2i(gx + turn.dx, gy + turn.dy);
    n += turn.next != h;
    h = turn.next;
  } while (k != k0 || h != heading);
  pts_used_ = n;
  loops_.push_back({first, n - first, 0, component, hole});  // area2: traceLoops()
  next_loop_id_ = gid + 1;
  return id;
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
  int64_t exact = 0;
  for (int i = 0; i < count; ++i)
    exact += cross(loop_pts_[size_t(first + i)], loop_pts_[size_t(first + (i + 1) % count)]);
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
void OutlineBuilder::simplifySleeve(int first, int count, double tol) {
  std::fill_n(keep_.begin() + first, count, uint8_t(0));
  keep_[size_t(first)] = 1;
  const Eigen::Vector2i* p = loop_pts_.data() + first;
  const double tol2 = tol * tol;
  for (int s = 0;;) {
    const double ax = p[s].x(), ay = p[s].y();
    double lx = 0, ly = 0, rx = 0, ry = 0;  // the cone's left (cross > 0) and right sides
    bool open = true;                       // no constraint yet
    int last = s + 1;
    for (int i = s + 1; i <= count; ++i) {
      const double vx = p[i == count ? 0 : i].x() - ax, vy = p[i == count ? 0 : i].y() - ay;
      if (open || (rx * vy - ry * vx >= 0 && vx * ly - vy * lx >= 0)) last = i;
      const double r2 = vx * vx + vy * vy;
      if (r2 <= tol2) continue;
      // v turned by +- asin(tol / r), times r^2 (only directions matter).
      const double cs = std::sqrt(r2 - tol2), sn = tol;
      const double wlx = vx * cs - vy * sn, wly = vx * sn + vy * cs;  // turned left
      const double wrx = vx * cs + vy * sn, wry = vy * cs - vx * sn;  // and right
      if (open) {
        lx = wlx, ly = wly, rx = wrx, ry = wry, open = false;
        continue;
      }
      if (vx * (lx + rx) + vy * (ly + ry) <= 0) break;  // facing away from the cone: the ring turned back
      if (lx * wly - ly * wlx < 0) lx = wlx, ly = wly;
      if (rx * wry - ry * wrx > 0) rx = wrx, ry = wry;
      if (rx * ly - ry * lx < 0) break;  // empty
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
// until none touch: the exact rings never do.
void OutlineBuilder::fixCrossings() {
  for (int round = 0; round < 64; ++round) {
    edges_.clear();
    Eigen::Vector2i lo = Eigen::Vector2i::Constant(std::numeric_limits<int>::max()), hi = -lo;
    int64_t extent = 0;
    for (size_t r = 0; r < ring_refs_.size(); ++r) {
      const int first = ring_refs_[r].first, count = ring_refs_[r].count;
      for (int i = 1, prev = 0; i <= count; ++i) {  // vertex 0 is always kept
        if (i < count && !keep_[size_t(first + i)]) continue;
        Edge e;
        e.ring = int(r), e.i0 = prev, e.i1 = i;
        e.a = loop_pts_[size_t(first + prev)], e.b = loop_pts_[size_t(first + (i == count ? 0 : i))];
        e.lo = e.a.cwiseMin(e.b), e.hi = e.a.cwiseMax(e.b);
        lo = lo.cwiseMin(e.lo), hi = hi.cwiseMax(e.hi), extent += (e.hi - e.lo).maxCoeff();
        edges_.push_back(e);
        prev = i;
      }
    }
    const int E = int(edges_.size());
    if (E < 4) return;
    // Edges in a uniform grid, cells about as large as an edge and as many as edges.
    const double area = double(hi.x() - lo.x() + 1) * double(hi.y() - lo.y() + 1);
    grid_.reset(lo.x(), lo.y(), hi.x(), hi.y(),
                std::max({double(kScale), double(extent) / E, std::sqrt(area / E)}));
    grid_.build(E, [&](int i, int* cx0, int* cx1, int* cy0, int* cy1) {
      const Edge& e = edges_[size_t(i)];
      *cx0 = grid_.cellX(e.lo.x()), *cx1 = grid_.cellX(e.hi.x()), *cy0 = grid_.cellY(e.lo.y()),
      *cy1 = grid_.cellY(e.hi.y());
    });
    bool any = false;
    for (int cy = 0; cy < grid_.ny; ++cy)
      for (int cx = 0; cx < grid_.nx; ++cx) {
        const size_t c = size_t(cy) * size_t(grid_.nx) + size_t(cx);
        for (int k = grid_.start[c]; k < grid_.start[c + 1]; ++k)
          for (int l = k + 1; l < grid_.start[c + 1]; ++l) {
            Edge &e = edges_[size_t(grid_.items[size_t(k)])], &f = edges_[size_t(grid_.items[size_t(l)])];
            if ((e.split && f.split) || (e.lo.array() > f.hi.array()).any() ||
                (f.lo.array() > e.hi.array()).any())
              continue;
            // Each pair once: in the cell of the corner of their boxes' overlap.
            if (grid_.cellX(std::max(e.lo.x(), f.lo.x())) != cx ||
                grid_.cellY(std::max(e.lo.y(), f.lo.y())) != cy)
              continue;
            const int n = ring_refs_[size_t(e.ring)].count;
            if (e.ring == f.ring && (e.i1 % n == f.i0 || f.i1 % n == e.i0)) continue;  // neighbours
            if (e.i1 - e.i0 == 1 && f.i1 - f.i0 == 1) continue;  // two exact cracks never touch
            if (segmentsTouch(e.a, e.b, f.a, f.b)) e.split = f.split = any = true;
          }
      }
    if (!any) return dropStrayHoles();
    bool split = false;
    for (const Edge& e : edges_)
      if (e.split) {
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
