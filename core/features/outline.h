// Boundary polygons and a triangulated 3-D outline of each planar segment.
//
// Method, per segment (its bounding box only; buffers reused across frames):
//  1. A padded binary mask of the segment's pixels in its bbox_px.
//  2. Crack following: boundaries run along pixel *edges*, so a ring's
//     shoelace area is exactly its pixel count and a 1-px-wide segment keeps
//     its area. One raster scan finds every loop: an untraced crack entering
//     the segment starts a new component's outer loop, one leaving it a hole
//     of the component whose boundary was crossed just before (as in Suzuki
//     & Abe's border following). Segment pixels are 8-connected (background
//     4-connected). Where two diagonal pixels touch, the corner is moved
//     1/32 px into the background on each of its two passes, so no ring
//     touches itself or another.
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
// Measured (tests/outline_test.cpp, Release, one thread, shared machine):
// synthetic 640 x 480 frames, 11.6 segments, ~1.2 ms per frame; 3-D area
// within 2.7 % (median 0.4 %) of the exact area of the pixels an outline
// stands for. Real frames: ICL-NUIM livingroom 33 segments 0.6 ms; 7-Scenes
// redkitchen 54 ragged segments 2.3 ms (the cost follows the boundary
// length: crack following, simplification, crossing checks and ear clipping
// take about a fifth each).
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
  // (std::invalid_argument otherwise) unless there are no segments. Each
  // segment's bbox_px is trusted when it holds exactly pixel_count pixels of
  // the segment, otherwise the whole image is searched for that segment.
  void run(const PlaneSegmentation& seg, std::vector<SegmentOutline>* out);

  const OutlineOptions& options() const { return opt_; }

 private:
  struct Loop {
    int first = 0, count = 0;  // into loop_pts_
    int64_t area2 = 0;         // twice the shoelace sum (v down): < 0 outer, > 0 hole
    int component = 0;
    bool hole = false;
  };
  struct RingRef {  // a chosen loop; keep_ says which of its vertices the simplification keeps
    int first = 0, count = 0;
  };
  struct Edge {  // of a simplified ring, from its vertex i0 to i1 (loop indices; i1 may be count, i.e. 0)
    int ring = 0, i0 = 0, i1 = 0;
    Eigen::Vector2i a, b, lo, hi;  // ends and bounding box
    bool split = false;
  };
  struct Node {  // of the ring being triangulated; y points up, so counter-clockwise is positive
    double x = 0, y = 0;
    uint32_t index = 0;  // into vertices_camera_m
    int prev = 0, next = 0;
    bool reflex = false;
    bool shared = false;  // a bridge's end: another node has the same position
    bool live = true;     // not cut off yet
  };
  // Buckets of items over a uniform grid of cells (compressed rows).
  struct Grid {
    double x0 = 0, y0 = 0, inv_cell = 1;
    int nx = 1, ny = 1;
    std::vector<int> start, fill, items;
    void reset(double x_min, double y_min, double x_max, double y_max, double cell);
    int cellX(double x) const;
    int cellY(double y) const;
    template <class CellRange>
    void build(int n, const CellRange& range);  // range(i, &cx0, &cx1, &cy0, &cy1)
  };

  void buildOne(const PlaneSegmentation& seg, int s, SegmentOutline* o);
  void fillMask(const cv::Mat& labels, int s, int u0, int v0, int u1, int v1);
  void traceLoops();
  int traceLoop(int x, int y, int heading, bool hole, int component);
  int64_t keptArea2(int first, int count) const;
  void simplifyRing(int first, int count);
  void simplifySleeve(int first, int count, double tol);
  int farthest(const Edge& e) const;
  void fixCrossings();
  bool insideRing(const RingRef& r, const Eigen::Vector2i& p) const;
  void dropStrayHoles();
  double orient(int a, int b, int c) const;
  bool locallyInside(int a, const Node& p) const;
  int addRing(const std::vector<Eigen::Vector2i>& ring, uint32_t first_index);
  void triangulate(SegmentOutline* o);
  void bridgeHole(int outer_start, int m);
  void earClip(int start, int count, std::vector<uint32_t>* triangles);
  void lift(const PlaneSegment& plane, SegmentOutline* o) const;

  PinholeIntrinsics K_;
  OutlineOptions opt_;
  // Padded mask of the current segment's bbox (255 segment, 0 not), and per
  // pixel the id of the loop through the crack on its left; ids from
  // loop_base_ on are the current segment's loops_, so it is never cleared.
  int mask_w_ = 0, mask_h_ = 0, mask_u0_ = 0, mask_v0_ = 0;
  std::vector<uint8_t> mask_;
  std::vector<uint32_t> crack_loop_;
  uint32_t next_loop_id_ = 1, loop_base_ = 1;
  std::vector<Loop> loops_;
  std::vector<Eigen::Vector2i> loop_pts_;  // vertices of all loops (the first pts_used_), 32 x image corners
  int pts_used_ = 0;
  std::vector<int64_t> component_area_;  // pixels of each component
  std::vector<RingRef> ring_refs_;       // outer, then kept holes
  std::vector<uint8_t> keep_, stray_;    // keep_ is parallel to loop_pts_
  std::vector<Edge> edges_;
  std::vector<std::vector<Eigen::Vector2i>> rings_;  // the simplified rings
  std::vector<Node> nodes_;
  std::vector<int> hole_start_, blockers_;
  Grid grid_;
};

}  // namespace facet::features
