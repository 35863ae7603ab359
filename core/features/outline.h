// Boundary polygons and a triangulated 3-D outline of each planar segment.
//
// Method (buffers reused across frames; outline_trace.cpp, outline.cpp,
// outline_triangulate.cpp):
//  1. The frame's labels narrowed to bytes and padded by a pixel of "none"
//     (one pass for all segments, in batches of 255: per-segment masks of
//     the bounding boxes cost more, since the boxes of ragged segments
//     overlap to ~1.7 frames of pixels).
//  2. Crack following: boundaries run along pixel *edges*, so a ring's
//     shoelace area is exactly its pixel count and a 1-px-wide segment keeps
//     its area. One raster scan finds every loop of every segment, each at
//     the top-left pixel of what it bounds (found 16 pixels at a time): a
//     segment's pixel with none of its pixels left, up-left, up or up-right
//     starts a new component's outer loop unless the crack on its left is
//     traced already, a non-segment pixel with the segment left of and
//     above it a hole of the component of that run of pixels (as in Suzuki
//     & Abe's border following). Segment pixels are 8-connected (background
//     4-connected). Where two diagonal pixels touch, the corner is moved
//     1/32 px into the background on each of its two passes, so no ring
//     touches itself or another. Each loop is followed forwards and
//     backwards at once (two independent chains of loads) by a branch-free
//     table of states.
//  3. The largest component (exact pixel count) keeps its outer loop and the
//     holes of at least min_hole_px pixels (smaller ones are filled). Rings
//     are simplified by greedy sleeve fitting within simplify_px (every
//     dropped vertex within the tolerance of the line through its kept
//     neighbours), halving the tolerance while a ring's area would change by
//     more than 3 %, so thin and small rings are not collapsed. Simplified
//     edges that touch another edge are split at their farthest dropped
//     vertex until none do, and holes the outline no longer contains are
//     dropped: the rings stay simple and disjoint.
//  4. Holes are bridged into the outer ring (rightmost first, along a ray to
//     a visible vertex) and the ring is ear-clipped. Vertices are integers
//     (32 x pixel-corner coordinates), so every orientation test is exact.
//  5. Each vertex is lifted to where its pixel ray meets the plane
//     n . p = rho; rays (nearly) parallel to it, or meeting it behind the
//     camera, are clamped to max_depth_m.
//
// Conventions: image pixel (u, v) has its centre at integer coordinates
// (core/camera.h), so vertices on pixel corners are at half-integers and the
// pixels of a segment lie in [-0.5, width - 0.5] x [-0.5, height - 0.5]. The
// outer ring is counter-clockwise *as seen on screen* (v down): its shoelace
// sum sum_i (u_i v_{i+1} - u_{i+1} v_i) / 2 is minus its pixel area; holes are
// clockwise on screen (positive sum); the segment is on the left of the
// direction of travel as seen on screen. Triangles are counter-clockwise on
// screen too, which makes their front face, (b - a) x (c - a), point towards
// the camera (as PlaneSegment::n_camera does).
//
// Measured (Release, one thread, shared 2-core machine): synthetic 640 x 480
// frames (tests/outline_test.cpp), 13 segments, ~0.9 ms per frame; 3-D area
// within 2.7 % (median 0.3 %) of the exact area of the pixels an outline
// stands for. Real frames, median per frame: 7-Scenes redkitchen, 66
// ragged segments, 2.6 ms (bench/features_bench BM_OutlineBuilder_7Scenes;
// 3.1-3.4 ms before the single-pass trace, same results); ICL-NUIM
// livingroom, 40 segments, 0.6 ms (0.9 ms before). Area error on those:
// |error| median 0.75 %, max 6 % (7-Scenes), 0.7 %, max 3.6 % (ICL). The
// cost follows the boundary length: on 7-Scenes crack following is ~30 %,
// simplification ~20 %, ear clipping ~20 %, crossing checks ~17 %, label
// narrowing ~6 %. The 1.5 ms aim for 7-Scenes is not met.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/camera.h"
#include "core/features/planes.h"

namespace facet::features {

struct OutlineOptions {
  double simplify_px = 1.5;  // simplification tolerance of the boundary polygons (0: exact staircase)
  int min_hole_px = 200;     // holes with fewer pixels than this are filled
  double max_depth_m = 10;   // depth of vertices whose ray grazes the plane (or meets it behind the camera)
  void Check() const;        // throws std::invalid_argument
};

struct SegmentOutline {
  // Boundary of the segment's largest connected component, image pixel
  // coordinates (pixel centres at integers, vertices on pixel corners),
  // counter-clockwise as seen on screen (see the file comment).
  std::vector<Eigen::Vector2f> outer_px;
  // Holes of that component with >= min_hole_px pixels, clockwise on screen.
  std::vector<std::vector<Eigen::Vector2f>> holes_px;
  // outer_px then every hole's vertices in order, each lifted onto the
  // segment's plane along its pixel ray (camera frame, metres).
  std::vector<Eigen::Vector3f> vertices_camera_m;
  // 3 indices per triangle into vertices_camera_m, covering the outer polygon
  // minus its holes, counter-clockwise on screen (front face towards the camera).
  std::vector<uint32_t> triangles;
  double area_m2 = 0;  // of the triangulated 3-D outline
  int components = 0;  // 8-connected components of the segment's pixels
  // Pixels of the chosen component (exact, before simplification and
  // without the filled holes).
  int component_pixels = 0;
};

class OutlineBuilder {
 public:
  // Throws std::invalid_argument for intrinsics that cannot describe a camera
  // or for bad options.
  explicit OutlineBuilder(const PinholeIntrinsics& K, const OutlineOptions& options = {});
  // One outline per segment of `seg`, in segment order; `out` is reused (its
  // vectors keep their capacity). seg.labels must be CV_32SC1 of K's size
  // (std::invalid_argument otherwise) unless there are no segments. The
  // whole image is searched for every segment (bbox_px and pixel_count are
  // not used).
  void run(const PlaneSegmentation& seg, std::vector<SegmentOutline>* out);

  const OutlineOptions& options() const { return opt_; }

 private:
  // Ring vertices are image pixel corners (u + 0.5, v + 0.5) times this, so
  // that a corner where two diagonal pixels touch can be moved 1 / kScale px
  // into the background on each of its two passes (ear clipping of rings that
  // touch is fragile) while every coordinate stays an integer.
  static constexpr int kScale = 32;
  using Label = uint8_t;  // of the padded label image
  static constexpr Label kNone = 0xff;
  static constexpr int kBatch = 0xff;  // segments per pass (labels 0 .. kBatch - 1)
  struct Loop {
    int first = 0, count = 0;  // into loop_pts_
    int64_t area2 = 0;         // twice the shoelace sum (v down): < 0 outer, > 0 hole
    int component = 0;         // into components_
    bool hole = false;
  };
  struct Component {
    int segment = 0;  // of the batch
    int64_t pixels = 0;
  };
  struct SegmentLoops {            // per segment of the batch
    int components = 0, best = 0;  // best: its largest component
    int first = 0, count = 0;      // into chosen_: the loops to outline
  };
  struct RingRef {  // a chosen loop; keep_ says which of its vertices the simplification keeps
    int first = 0, count = 0;
  };
  struct Edge {  // of a simplified ring, from its vertex i0 to i1 (loop indices; i1 may be count, i.e. 0)
    Eigen::Vector2i a, b;
    int ring = 0, i0 = 0, i1 = 0;
  };
  struct Box {  // an edge's bounding box
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  struct Node {  // of the ring being triangulated; y points up, so counter-clockwise is positive
    int x = 0, y = 0;
    uint32_t index = 0;  // into vertices_camera_m
    int prev = 0, next = 0;
    int64_t turn = 0;  // orient(prev, this, next), kept current by earClip()
    bool reflex = false;
    bool shared = false;  // a bridge's end: another node has the same position
    bool live = true;     // not cut off yet
  };
  struct Blocker {  // a vertex that may block an ear, as binned in grid_
    int x = 0, y = 0, node = 0;
  };
  // Buckets of items over a uniform grid of square cells (compressed rows),
  // 2^shift lattice units wide (outline_grid.h).
  struct Grid {
    int x0 = 0, y0 = 0, shift = 0, nx = 1, ny = 1;
    std::vector<int> start, fill, items;
    void reset(int x_min, int y_min, int x_max, int y_max, double cell);
    int cellX(int x) const { return (x - x0) >> shift; }  // x within the grid
    int cellY(int y) const { return (y - y0) >> shift; }
    template <class CellRange>
    void build(int n, const CellRange& range);  // range(i, &cx0, &cx1, &cy0, &cy1)
  };

  void buildOne(const PlaneSegmentation& seg, int s, int local, SegmentOutline* o);
  void fillLabels(const cv::Mat& labels, int base, int n);
  void traceLoops(int segments);
  struct TraceState;
  static int runStart(const Label* row, int x);
  int traceLoop(const TraceState* states, Label t, int x, int y, int heading, bool hole, int component);
  int64_t keptArea2(int first, int count) const;
  void simplifyRing(int first, int count);
  void simplifySleeve(int first, int count, double tol);
  int farthest(const Edge& e) const;
  void fixCrossings();
  bool insideRing(const RingRef& r, const Eigen::Vector2i& p) const;
  void dropStrayHoles();
  int64_t orient(int a, int b, int c) const;
  bool locallyInside(int a, const Node& p) const;
  int addRing(const std::vector<Eigen::Vector2i>& ring, uint32_t first_index);
  void triangulate(SegmentOutline* o);
  void bridgeHole(int outer_start, int m);
  void earClip(int start, int count, std::vector<uint32_t>* triangles);
  void lift(const PlaneSegment& plane, SegmentOutline* o) const;

  PinholeIntrinsics K_;
  OutlineOptions opt_;
  // The frame's labels (of the batch) padded by a pixel of kNone, and per
  // pixel the ids of the loops through the crack on its left, going south
  // ([2 k]) and north ([2 k + 1]); ids from loop_base_ on are this batch's
  // loops_, so it is never cleared.
  int lab_w_ = 0, lab_h_ = 0, scratch_slot_ = 0;
  std::vector<Label> lab_;
  std::vector<uint32_t> crack_;
  uint32_t next_loop_id_ = 1, loop_base_ = 1;
  std::vector<Loop> loops_;
  std::vector<Eigen::Vector2i> loop_pts_;  // vertices of all loops (the first pts_used_), 32 x image corners
  std::vector<Eigen::Vector2i> back_pts_;  // traceLoop()'s reverse walk
  int pts_used_ = 0;
  std::vector<Component> components_;
  std::vector<SegmentLoops> seg_loops_;
  std::vector<int> chosen_;                  // loops to outline, grouped by segment
  std::vector<RingRef> ring_refs_;           // outer, then kept holes
  std::vector<uint8_t> keep_, stray_;        // keep_ is parallel to loop_pts_
  std::vector<Eigen::Vector2d> sleeve_pts_;  // the ring being simplified
  std::vector<Edge> edges_, exact_edges_;    // fixCrossings(): simplified edges first, then exact ones
  std::vector<Box> boxes_;
  std::vector<uint8_t> split_;
  std::vector<std::vector<Eigen::Vector2i>> rings_;  // the simplified rings
  std::vector<Node> nodes_;
  std::vector<int> hole_start_;
  std::vector<Blocker> blockers_, binned_;  // binned_: blockers_ in grid_'s item order
  Grid grid_;
};

}  // namespace facet::features
