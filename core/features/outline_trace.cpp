// OutlineBuilder, first step: the boundary loops of every segment of a frame
// by crack following in one raster pass over its labels (see outline.h).
// Simplification and the crossing check are in outline.cpp, triangulation
// in outline_triangulate.cpp.
#include <algorithm>
#include <opencv2/core/hal/intrin.hpp>

#include "core/features/outline.h"

namespace facet::features {

namespace {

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

// x + 2^32 y: for x >= 0 the bytes of Eigen::Vector2i(x, y) (how the trace
// stores a ring vertex), and steps add up as the coordinates do while x
// stays >= 0.
constexpr int64_t packCorner(int x, int y) { return int64_t(x) + int64_t(y) * (int64_t(1) << 32); }
static_assert(sizeof(Eigen::Vector2i) == 8, "ring vertices are packed in one word");

}  // namespace

// The follower's state after a turn (heading h, pixel-ahead code c) onto
// heading kTurn.t[h][c].next: everything the next step needs relative to k
// (the pixel south-east of the corner), so that the loop has no branch and
// only the two pixel loads and this table's lookup on its critical path.
struct alignas(64) OutlineBuilder::TraceState {  // 64 bytes: indexing is a shift
  // Fields are as wide as what they are added to, so that most are one
  // instruction with a memory operand. A corner (x, y) is packed as
  // x + 2^32 y (x, y >= 0, also after a saddle move), stored as one word.
  int64_t dk;           // the step of k
  int64_t left, right;  // from k before the step: the pixels ahead-left and ahead-right of the corner reached
  // The step's crack is recorded in crack_[(2 k & mask) + slot]: a vertical
  // one's (mask ~0), a horizontal one's in a scratch slot (mask 0).
  int64_t mask, slot;
  int64_t step;       // of the corner, packed
  int64_t move;       // of the corner reached by the turn (a saddle), packed
  int32_t row;        // 4 x the heading: the states after the next turn are row .. row + 3
  int16_t area_sign;  // vertical cracks: + x going south, - x going north
  int16_t turned;     // the turn changed the heading: the corner is kept
};

// The labels base .. base + n - 1 as 0 .. n - 1, every other one kNone, with
// one pixel of kNone round the image so that tracing never leaves it.
void OutlineBuilder::fillLabels(const cv::Mat& labels, int base, int n) {
  lab_w_ = K_.width + 2, lab_h_ = K_.height + 2;
  const size_t size = size_t(lab_w_) * size_t(lab_h_);
  if (lab_.size() != size) {
    lab_.assign(size, kNone);
    crack_.assign(2 * size + 1, 0u);  // + traceLoop()'s scratch slot
    scratch_slot_ = int(2 * size);
    next_loop_id_ = 1;
  }
  for (int v = 0; v < K_.height; ++v) {
    const int32_t* in = labels.ptr<int32_t>(v);
    Label* row = lab_.data() + size_t(v + 1) * size_t(lab_w_) + 1;
    int u = 0;
#if CV_SIMD128
    // 16 at a time: l - base, saturated to 16 bits, where that is in [0, n),
    // else kNone (all SSE2).
    const cv::v_int32x4 vbase = cv::v_setall_s32(base);
    const cv::v_int16x8 vn = cv::v_setall_s16(short(n)), vnone = cv::v_setall_s16(kNone),
                        vm1 = cv::v_setall_s16(-1);
    auto narrow = [&](const int32_t* p) {
      const cv::v_int16x8 d = cv::v_pack(cv::v_load(p) - vbase, cv::v_load(p + 4) - vbase);
      return cv::v_select((d > vm1) & (vn > d), d, vnone);
    };
    for (; u + 16 <= K_.width; u += 16)
      cv::v_store(row + u, cv::v_pack_u(narrow(in + u), narrow(in + u + 8)));
#endif
    for (; u < K_.width; ++u) {
      const uint32_t l = uint32_t(in[u]) - uint32_t(base);
      row[u] = l < uint32_t(n) ? Label(l) : kNone;
    }
  }
}

void OutlineBuilder::traceLoops(int segments) {
  loops_.clear(), components_.clear();
  pts_used_ = 0;
  const int W = lab_w_;
  if (next_loop_id_ > 0x7fffffffu - uint32_t(lab_w_) * uint32_t(lab_h_)) {  // ids about to wrap
    std::fill(crack_.begin(), crack_.end(), 0u);
    next_loop_id_ = 1;
  }
  loop_base_ = next_loop_id_;
  // Per heading, with k the pixel south-east of the corner: the step of k,
  // and the pixels ahead-left and ahead-right of the corner reached. A
  // vertical crack is recorded by the pixel east of it: going south (the
  // segment east of it) in crack_[2 k], north (west of it) in crack_[2 k + 1].
  const int step_k[4] = {1, W, -1, -W};
  const int ahead_left[4] = {-W, 0, -1, -W - 1},
            ahead_right[4] = {0, -1, -W - 1, -W};  // ne, se, sw, nw; se, sw, nw, ne
  const int slot[4] = {scratch_slot_, 0, scratch_slot_, 1 - 2 * W};
  TraceState states[32];  // forward, then reverse (see traceLoop)
  const int nw = -W - 1, ne = -W, sw = -1, se = 0;
  const int behind_left[4] = {nw, ne, se, sw}, behind_right[4] = {sw, nw, ne, se};
  auto step = [&](TraceState& st, int h, int sign) {  // sign -1: the step of heading h walked backwards
    st.dk = sign * step_k[h];
    st.mask = h & 1 ? ~int64_t(0) : 0, st.slot = slot[h], st.row = 4 * h;
    st.step = sign * packCorner(h == 0   ? kScale
                                : h == 2 ? -kScale
                                         : 0,
                                h == 1   ? kScale
                                : h == 3 ? -kScale
                                         : 0);
    st.area_sign = int16_t(h == 1 ? 1 : h == 3 ? -1 : 0);
  };
  for (int h = 0; h < 4; ++h)
    for (int c = 0; c < 4; ++c) {
      const Turn turn = kTurn.t[h][c];
      const int nh = turn.next;
      TraceState& f = states[4 * h + c];
      step(f, nh, 1);
      f.left = step_k[nh] + ahead_left[nh], f.right = step_k[nh] + ahead_right[nh];
      f.move = packCorner(turn.dx, turn.dy), f.turned = nh != h;
      // Reverse: the forward walk left this corner on heading h and came in
      // on h_in (h + 1 after a left turn, h straight on, h - 1 after a right
      // turn: the mirror of the forward rule, c the code of the pixels behind
      // the corner). The corner moves as the forward turn moved it, whose
      // code is that of the pixels ahead of h_in.
      const int h_in = c == 0 ? (h + 1) & 3 : c == 1 ? h : (h + 3) & 3;
      TraceState& r = states[16 + 4 * h + c];
      step(r, h_in, -1);
      r.left = behind_left[h_in], r.right = behind_right[h_in];
      auto isSegment = [&](int q) {  // the corner's pixels: ahead of h the segment's (left) and not (right)
        return q == ahead_left[h] || q == behind_left[h] ? q == ahead_left[h] || (c & 1)
                                                         : q == behind_right[h] && (c & 2);
      };
      const Turn in =
          kTurn.t[h_in][int(isSegment(ahead_left[h_in])) | (int(isSegment(ahead_right[h_in])) << 1)];
      r.move = packCorner(in.dx, in.dy), r.turned = h_in != h;
    }
  // A loop is met first (in raster order) at the top-left pixel of what it
  // bounds: of a component, a pixel with none of the segment's pixels left,
  // up-left, up or up-right of it; of a hole, a pixel not the segment's with
  // the segment's pixels left of and above it. Such pixels are found 16 at a
  // time, and a loop is traced from one whose crack on its left is untraced.
  for (int j = 1; j + 1 < lab_h_; ++j) {
    const Label* m = lab_.data() + size_t(j) * size_t(W);
    const uint32_t* ck = crack_.data() + 2 * size_t(j) * size_t(W);
    for (int x0 = 1; x0 < W; x0 += 16) {
      unsigned outer = 0, hole = 0;
#if CV_SIMD128
      if (x0 + 16 <= W) {
        using cv::v_load;
        const cv::v_uint8x16 cur = v_load(m + x0), left = v_load(m + x0 - 1);
        const cv::v_uint8x16 step = cur != left;
        if (cv::v_signmask(step) == 0) continue;  // both kinds of pixel differ from their left neighbour
        const cv::v_uint8x16 up = v_load(m + x0 - W), none = cv::v_setall_u8(kNone);
        outer = unsigned(cv::v_signmask(step & (cur != none) & (cur != v_load(m + x0 - W - 1)) & (cur != up) &
                                        (cur != v_load(m + x0 - W + 1))));
        hole = unsigned(cv::v_signmask(step & (left != none) & (left == up)));
      } else
#endif
        for (int i = 0; i < 16 && x0 + i < W; ++i) {
          const Label* p = m + x0 + i;
          outer |= unsigned(p[0] != kNone && p[0] != p[-1] && p[0] != p[-W - 1] && p[0] != p[-W] &&
                            p[0] != p[1 - W])
                   << i;
          hole |= unsigned(p[-1] != kNone && p[-1] == p[-W] && p[0] != p[-1]) << i;
        }
      for (unsigned d = outer | hole; d; d &= d - 1) {
        const int i = __builtin_ctz(d), x = x0 + i;
        // A hole of segment m[x - 1], of the component of the run of its
        // pixels that ends there (whose first crack is traced already).
        if ((hole >> i & 1) && ck[2 * x + 1] < loop_base_) {
          const uint32_t run = ck[2 * runStart(m, x - 1)];
          traceLoop(states, m[x - 1], x, j + 1, 3, true, loops_[size_t(run - loop_base_)].component);
        }
        // A new component of segment m[x]: its outer loop.
        if ((outer >> i & 1) && ck[2 * x] < loop_base_) {
          components_.push_back({int(m[x]), 0});
          traceLoop(states, m[x], x, j, 1, false, int(components_.size()) - 1);
        }
      }
    }
  }
  // Outer loops have area2 < 0 and holes > 0: this adds the pixels inside an
  // outer loop and removes those inside a hole.
  for (const Loop& l : loops_) components_[size_t(l.component)].pixels -= l.area2 / 2;
  // Per segment: its components, the largest (the first of equals, in raster
  // order), and the loops of that one to outline, in raster order.
  seg_loops_.assign(size_t(segments), SegmentLoops{});
  for (size_t c = 0; c < components_.size(); ++c) {
    SegmentLoops& sl = seg_loops_[size_t(components_[c].segment)];
    if (sl.components++ == 0 || components_[c].pixels > components_[size_t(sl.best)].pixels) sl.best = int(c);
  }
  auto chosen = [&](const Loop& l) {
    return l.component == seg_loops_[size_t(components_[size_t(l.component)].segment)].best &&
           (!l.hole || l.area2 / 2 >= opt_.min_hole_px);
  };
  for (const Loop& l : loops_)
    if (chosen(l)) ++seg_loops_[size_t(components_[size_t(l.component)].segment)].count;
  int first = 0;
  for (SegmentLoops& sl : seg_loops_) sl.first = first, first += sl.count, sl.count = 0;
  chosen_.resize(size_t(first));
  for (size_t i = 0; i < loops_.size(); ++i)
    if (chosen(loops_[i])) {
      SegmentLoops& sl = seg_loops_[size_t(components_[size_t(loops_[i].component)].segment)];
      chosen_[size_t(sl.first + sl.count++)] = int(i);
    }
  keep_.resize(size_t(pts_used_));
}

// The first pixel of the run of equal labels that ends at m[x] (the row's
// pixel 0 is kNone, another label than the run's), 16 at a time.
int OutlineBuilder::runStart(const Label* m, int x) {
  const Label t = m[x];
#if CV_SIMD128
  for (; x > 16; x -= 16) {  // m[x] is t: the 16 before it
    const unsigned d = unsigned(cv::v_signmask(cv::v_load(m + x - 16) != cv::v_setall_u8(t)));
    if (d) return x - 16 + (31 - __builtin_clz(d)) + 1;
  }
#endif
  while (m[x - 1] == t) --x;
  return x;
}

// Follows the cracks with segment t on the left (as seen on screen) from
// corner (x, y) of the padded label image, heading 0 east, 1 south, 2 west,
// 3 north, and from there backwards at the same time until the two walks
// meet: two independent chains of loads, which the processor overlaps. The
// walks have no data-dependent branches (turns are too irregular to
// predict): every step stores a corner, kept when it turns.
int OutlineBuilder::traceLoop(const TraceState* states, Label t, int x, int y, int heading, bool hole,
                              int component) {
  const Label* m = lab_.data();
  uint32_t* crack = crack_.data();
  // Locals, so that the stores below cannot alias them.
  int64_t* pts = reinterpret_cast<int64_t*>(loop_pts_.data());
  int64_t* back = reinterpret_cast<int64_t*>(back_pts_.data());
  size_t capacity = loop_pts_.size(), back_capacity = back_pts_.size();
  const int id = int(loops_.size());
  const uint32_t gid = loop_base_ + uint32_t(id);
  const int first = pts_used_;
  ptrdiff_t k = ptrdiff_t(y) * lab_w_ + x, kr = k;
  int n = first, nb = 0;
  int64_t area = 0;  // kScale / 2 x the loop's area2
  // Image corner coordinates times kScale: label image corner (x, y) is image corner (x - 1, y - 1).
  int64_t corner = packCorner((x - 1) * kScale, (y - 1) * kScale), corner_r = corner;
  const TraceState* s = states + 4 * heading + 1;       // forward: straight on, no move
  const TraceState* r = states + 16 + 4 * heading + 1;  // reverse: the forward walk leaves on `heading`
  for (;;) {
    // Forward: the step of s, then the turn at the corner reached.
    if (size_t(n) >= capacity) {
      loop_pts_.resize(2 * capacity + 1024);
      pts = reinterpret_cast<int64_t*>(loop_pts_.data()), capacity = loop_pts_.size();
    }
    crack[((2 * k) & s->mask) + s->slot] = gid;
    area += s->area_sign * int64_t(int32_t(corner));  // x
    corner += s->step;
    const int c = int(m[k + s->left] == t) | (int(m[k + s->right] == t) << 1);
    k += s->dk;
    s = states + s->row + c;
    pts[n] = corner + s->move;
    n += s->turned;
    if (k == kr && s->row == r->row) break;  // met: each crack is walked once
    // Reverse: the turn the forward walk made at this corner, then the step
    // back along the crack it came in on.
    if (size_t(nb) >= back_capacity) {
      back_pts_.resize(2 * back_capacity + 1024);
      back = reinterpret_cast<int64_t*>(back_pts_.data()), back_capacity = back_pts_.size();
    }
    const int cr = int(m[kr + r->left] == t) | (int(m[kr + r->right] == t) << 1);
    r = states + 16 + r->row + cr;
    back[nb] = corner_r + r->move;
    nb += r->turned;
    kr += r->dk, corner_r += r->step;
    crack[((2 * kr) & r->mask) + r->slot] = gid;
    area += r->area_sign * int64_t(int32_t(corner_r));
    if (k == kr && s->row == r->row) break;
  }
  // The forward corners, then the reverse ones backwards (the start corner last).
  if (size_t(n + nb) > loop_pts_.size()) loop_pts_.resize(2 * size_t(n + nb) + 1024);
  std::reverse_copy(back_pts_.begin(), back_pts_.begin() + nb, loop_pts_.begin() + n);
  n += nb;
  pts_used_ = n;
  loops_.push_back({first, n - first, 2 * area / kScale, component, hole});
  next_loop_id_ = gid + 1;
  return id;
}

}  // namespace facet::features
