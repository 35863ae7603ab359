// Planar surface segments of an organised point cloud (method.md step 3).
//
// Method: cell-based region growing in the manner of CAPE (Proenca & Gao 2018):
//  1. The image is tiled into square cells (16 x 16 px by default). Each cell's
//     running sums (count, sum p, sum p p^T) give a PCA plane, with the depth
//     noise's expected scatter subtracted (ray_noise_correction); a cell is planar
//     when it is mostly valid and its RMS residual along the normal is within
//     `cell_residual_sigmas` of the Kinect noise at its depth (not a fixed mm
//     threshold, so far walls are not rejected and near clutter is).
//  2. Regions grow from the most planar unassigned cell over 4-neighbouring
//     planar cells whose *points* fit the region's running plane: RMS
//     point-to-plane distance (from the cell's sums, no pixel loop) within
//     `grow_distance_sigmas` sigma_n, normal within `grow_max_angle_deg`,
//     and whose mean lies on that plane within its own standard error, the
//     plane's prediction error there and a systematic share of sigma_n
//     (offsetTolerance()). Regions passing the same tests are then merged,
//     also across a gap of `merge_gap_cells` (shelf boards in front of a back
//     panel) -- but not through a cell seen well behind both
//     (`see_through_m`: two cabinets in a row with the wall between them are
//     two surfaces; a wall behind a table leg is one).
//     Before merging, each region is refitted robustly over its cells'
//     means, and connected groups of cells a step off its plane split off
//     (plane_split.cpp: a picture 3 cm proud of a wall at 3.5 m, where one
//     pixel's noise is 2-3 cm but a cell mean's 1-2 mm); merging never
//     rejoins them.
//  3. Pixel refinement: every valid pixel joins the region, among those of its
//     own and the 8 neighbouring cells, with the smallest point-to-plane
//     distance if that is within `pixel_distance_sigmas` sigma (per-point sigma
//     along the normal); against a plane parallel to it, the region the
//     pixel's cell grew into keeps it unless the other is nearer by
//     `own_region_bonus` sigma^2. This recovers boundary and non-planar cells.
//  3a. Step split (plane_step.cpp): in large segments, 4 x 4 px blocks whose
//     mean lies a few standard errors off the plane seed parts; a part that
//     is a sharp step off the plane, with its surroundings on it and another
//     colour, becomes a segment parallel to it (a door frame 2 cm proud of
//     its wall at 3.4 m, narrower than a cell and within one pixel's noise).
//     A part that other segments enclose once its holes are filled (a
//     bookcase back between its shelves; plane_step_isolated.cpp,
//     step_isolated) has no border with the plane to be sharp across: its
//     offset and its colour against the segment farther out decide.
//  3b. Optional fine pass (plane_fine.cpp, fine_cell_size_px): the pixels no
//     segment took (and those of segments too small to keep) are tiled
//     again with 8 px cells and grown, merged and assigned the same way:
//     surfaces narrower than a cell (table aprons and legs, shelf boards);
//     a region whose normal its pixels do not fix (fine_max_tilt_deg) makes
//     no segment.
//  3c. Crease pieces (plane_dissolve.cpp, crease_piece_max_px): at 3-4.5 m
//     a cell over a crease is within 3 sigma of some plane between the two
//     surfaces, and a few such cells make a small segment 30-80 deg off
//     both. One whose pixels nearly all fit two larger neighbours' planes,
//     which meet it at an angle, is dissolved into them.
//  3d. Residual pass (plane_residual.cpp, residual_min_pixels): after 3c,
//     the pixels still unclaimed (and those of candidates too small to
//     keep) are grouped on 4 x 4 px blocks into pieces of continuous depth
//     (no step over 3 % of the depth, nor a bend of the blocks' inverse
//     depths, residual_step_sigmas, which shows a smaller step);
//     each piece of at least residual_min_pixels is searched by RANSAC for
//     up to residual_max_planes planes, each kept only when it takes that
//     many pixels, its normal is fixed by them (fine_max_tilt_deg), they
//     scatter about it as the noise does and it is at least
//     residual_min_width_px wide: a table leg's face 20 px wide at 1.2 m.
//     Candidates under residual_absorb_px offer their pixels too (a door
//     frame's fragment, a sofa side's), and give up those a plane takes.
//  4. Each segment is refitted from all its pixels by weighted PCA (weights
//     1 / sigma_i^2 along the region plane's normal, applied per cell at the
//     centroid of the cell's pixels of that segment, which is what makes the
//     pass cheap). Segments with fewer than `min_pixels` pixels are
//     dropped; neighbouring segments on one plane are merged
//     (merge_coplanar_segments; small segments' own uncertainty widens the
//     test; cells seen through between them do not make them neighbours). The (s1, s2, rho) covariance is the inverse
//     of the information sum_i J_i^T J_i / sigma_i^2 times
//     covariance_inflation, plus a cluster-robust term over the cells and
//     the border cells' per-segment parts (CR3: residuals over 1 - leverage),
//     after a refit with Huber weights on the cells' mean residuals, and
//     a crease term (crease_covariance; plane_fit.cpp).
//
// Measured (tests/planes_test.cpp, bench/features_bench.cpp): on 13
// synthetic 640 x 480 frames with full noise, recall 89 % (86 % within 3 m;
// with the fine pass 93 % and 94 %) of the ground-truth planes with >= 2000
// px, normal error median 0.09 deg, offset error median 0.5 mm, 10.9 % of
// the segments on two planes, 1.6 % of the planes in several; covariance
// mean NEES 4.3 (3 DoF: bar 2.1-4.5; median 1.5, ideal 2.37) with
// covariance_inflation = 8 plus the cluster-robust term, the cell-level
// Huber refit and the crease term, the growth gate, the crease bonus and
// the step smoothing; the tail is under-segmented planes (best 90 % 2.0).
// Timing: see the benchmark (the fine pass costs ~1 ms on 7-Scenes, the
// step split ~0.4 ms, crease pieces ~0.3 ms).
//
// Conventions: camera frame (x right, y down, z forward), metres. The normal
// points towards the camera, so rho = n . p is negative and -rho is the
// distance of the plane from the camera centre (as synth::VisiblePlane).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <Eigen/StdVector>
#include <cstdint>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/features/depth_noise.h"
#include "core/point_cloud.h"

namespace facet::features {

struct PlaneSegmenterOptions {
  int cell_size_px = 16;                 // 40 x 30 cells on 640 x 480
  double min_cell_valid_fraction = 0.8;  // a cell needs this share of valid pixels to be planar
  double cell_residual_sigmas = 3.0;     // planar cell: RMS residual <= this * sigma_n at its depth ...
  double cell_residual_floor_m = 0.001;  // ... plus this (real sensors have structured error; mm units)
  // Growing: a cell joins when the RMS distance of its points to the region's
  // plane is within this * sigma_n at the cell (+ the floor). Testing the points
  // rather than the cell's own normal matters at range, where the 1/8 px
  // disparity steps tilt 16 px cell fits by many degrees.
  double grow_distance_sigmas = 2.5;
  double grow_offset_sigmas = 2.5;     // and the cell's centroid within this * sigma_n of the plane, at most;
  // ... and within offset_mean_sigmas standard errors of (the cell's mean, the
  // region plane's prediction there) plus offset_model_fraction * sigma_n (see
  // offsetTolerance()). The same test merges regions.
  double offset_mean_sigmas = 3.0;
  double offset_model_fraction = 1.0;
  double offset_floor_m = 0.003;  // real Kinect depth has mm-scale structured error at any range
  // Colour (optional input): across neighbouring cells whose mean colours
  // differ by more than colour_step (8-bit units, any channel) the offset test
  // uses offset_model_fraction_colour_edge instead -- a picture 3 cm proud of
  // a wall at 3.5 m is within one sigma of it, but not of its colour. 0: off
  // (the default: on synthetic frames 24 lifts recall by ~1 point, on
  // 7-Scenes it splits textured floors -- 41 vs 25 split surfaces in 10 frames).
  int colour_step = 0;
  double offset_model_fraction_colour_edge = 0.3;
  // Remove the depth noise's expected scatter before the cell and region fits
  // (unbiased normals for small far regions).
  bool ray_noise_correction = true;
  double grow_max_angle_deg = 30.0;    // and the cell normal within this (stops growing round creases)
  // ... and within grow_angle_sigmas times the cell normal's own standard
  // error (independent points; the depth error's correlation makes the true
  // one ~2.8 times that) plus 5 degrees, whichever is smaller: at 3.3 m a
  // cell's normal is known to ~2.5 degrees, so a door open 20 deg from its
  // wall passes the 30 deg test and the region grows round the crease. 0:
  // off. At 8 (the default) the mean NEES on synthetic frames is 4.3 instead
  // of 5.3 with recall unchanged (tests/planes_test.cpp); on 7-Scenes 13 %
  // more segments (18 % without the crease bonus), on clutter (real warp is
  // beyond the noise model), while the split surfaces of
  // tests/extractor_test.cpp fall (25 -> 20; ICL-NUIM 15 -> 12) and the
  // recogniser's figures hold or gain (README, "Features").
  double grow_angle_sigmas = 8.0;
  double merge_angle_deg = 5.0;        // merging regions: normals within this, points fitting each other
  // Finally, segments that are neighbours (candidates together in at least
  // merge_min_shared_cells cells' 3 x 3 neighbourhoods), parallel within
  // merge_angle_deg and on each other's plane become one.
  bool merge_coplanar_segments = true;
  int merge_min_shared_cells = 2;
  // ... and, unless 0, when their joint fit's mean weighted squared residual
  // is at most this times the two fits' apart: the tests above widen with
  // each plane's own uncertainty, large across a narrow strip (a table's
  // apron, 9 px tall at 1.75 m, passed them with its leg's face, parallel
  // and 35 mm behind; their ratio 4.8). Over 1000 7-Scenes and 181 ICL-NUIM
  // frames no pair that passed the other tests had more than 3.75 and 2.76
  // (real sensors' low-frequency distortion: a joint fit of a wall's two
  // halves leaves more than each alone); at 2 a 7-Scenes unknown place was
  // accepted (29 of 33 rejected, under its bar).
  double merge_max_chi2_ratio = 4.0;
  int merge_gap_cells = 1;             // regions this many cells apart may merge (0: only touching)
  double pixel_distance_sigmas = 3.0;  // refinement: a pixel joins a plane within this * its sigma_n
  double pixel_distance_floor_m = 0.001;
  // Which candidate takes a pixel that several gates take, in the pixel
  // refinement and the fine pass: the nearest in metres (false, the default)
  // or in units of each plane's own gate, d^2 / (k^2 sigma_n^2 + floor^2)
  // (true; the crease-piece dissolve always uses this one). At a crease the planes' noise along
  // their normals differs by up to 10x (a table top at 3.6 m seen at a
  // grazing angle: ~3 mm; the wall behind it: ~2 cm), and "nearest in
  // metres" gives the table the wall's pixels up to ~2 cm above it (640 px
  // of a 4700 px segment there, 0.7 deg of tilt). On tests/planes_test.cpp
  // true takes the segments on two planes from 9.5 to 5.8 % and the mean
  // NEES from 9.1 to 8.1 without the crease term (with it, the default,
  // 6.2 -> 6.6); the synthetic recognition subsets gain three queries (one
  // unknown fewer is rejected; measured without the crease term). It is off because a crease's
  // image boundary then moves towards the less noisy plane: on 7-Scenes
  // frames 0-999, 8 % fewer plane-plane intersection lines (22 663 -> 20 824)
  // and 7 % more occluding ones, 28 instead of 25 split surfaces in
  // tests/extractor_test.cpp's 10 frames, and together with the fine pass
  // a mean NEES of 11.5 instead of 9.2 (recall 92.6 % either way; both
  // without the crease term).
  bool normalised_assignment = false;
  // Refinement: for a pixel of a cell grown into a region, another candidate
  // plane must be nearer by this many sigma^2 (squared distance) to take it
  // (see refinePixels()); 0: always the nearest candidate plane.
  double own_region_bonus = 2.0;
  // The same against a candidate that meets the own region at a crease (not
  // parallel); 0: the nearest plane takes the pixel there. 0.5 (the default)
  // keeps narrow strips' pixels out of the wall beside them: mean NEES 5.0 ->
  // 4.3 on tests/planes_test.cpp (a wall strip at 3.7 m: 106 -> 42). 2 does
  // more (3.8) but costs the recogniser three synthetic "both" queries and
  // two 7-Scenes unknowns, 0.6 already one "both" query.
  double crease_own_bonus = 0.5;
  int min_pixels = 500;  // smaller segments are dropped
  // Region split (plane_split.cpp): regions of at least split_min_cells cells
  // are refitted robustly over their cells' means; connected groups of at
  // least split_min_part_cells cells off the plane by more than their noise
  // plus split_model_fraction sigma_n + offset_floor_m become regions of
  // their own (a picture on a wall at 3.5 m). split_min_cells 0: off.
  int split_min_cells = 6;
  int split_min_part_cells = 4;
  double split_model_fraction = 1.0;
  // ... and only where the cell means jump across the part's border by at
  // least this share of its offset (a step; a real sensor's warp is gradual).
  double split_step_fraction = 0.5;
  // Merging never bridges a cell whose mean lies this far (plus 3 standard
  // errors) behind both planes: a see-through gap between two coplanar
  // objects (cabinets in a row, a sofa seat and a table top). 0: off.
  double see_through_m = 0.03;
  // Second pass over the pixels no segment took, with cells of this size and
  // at least fine_min_valid_fraction of them unclaimed and valid: surfaces
  // narrower than a cell (table aprons and legs, shelf boards, door leaves
  // seen edge-on). 0: off (the default: on 7-Scenes it costs ~1 ms a frame
  // and splits more real surfaces, 19 vs 15 in 10 frames; on synthetic
  // frames it lifts recall from 89 to 93 %, see tests/planes_test.cpp).
  int fine_cell_size_px = 0;
  // Residual pass (plane_residual.cpp): the pixels still unclaimed after the
  // passes above, in pieces of continuous depth of at least this many
  // pixels, are searched for planes by RANSAC (the refinement's gate; at most
  // residual_max_planes per piece; each needs this many pixels and a normal
  // its pixels fix, fine_max_tilt_deg): a table leg's faces, a door leaf
  // seen edge-on. 0: off.
  // On synthetic frames recall 89.3 -> 90.2 % alone, 91.8 % with
  // residual_absorb_px, mean NEES 4.30 -> 4.30 (at 1000 px without absorbing
  // the recogniser lost a synthetic "both" query, under its bar). With
  // absorbing it adds 17 % to the segmenter's instructions on 7-Scenes
  // frames (callgrind), where a fifth of the pixels are unclaimed; the
  // passes before count the free pixels for it, so it scans no labels.
  int residual_min_pixels = 1500;
  // Candidates under this many pixels offer theirs to the residual pass too
  // (those under min_pixels always do): a narrow surface's plane often has
  // a fragment of 500-800 px beside the unclaimed rest, cut off by a
  // neighbour's gate (a door frame 2 cm proud of its wall at 2.4 m, a
  // sofa's side). On synthetic frames recall 90.2 -> 91.8 %, mean NEES 4.28
  // -> 4.30, segments over 10 deg off their plane 13 -> 12 (a door frame's
  // fragment, 12 deg off, is now part of it); at 1200 a 1000-1200 px
  // segment is taken apart and the NEES is 6.
  int residual_absorb_px = 800;
  // Pieces: 4 x 4 px blocks of free pixels join when their mean depths
  // differ by under a step (3 % of the depth, or 4 sigma), and, unless 0,
  // when the second difference of their inverse depths along the row or
  // column is within this many standard errors: zero on any plane, it shows
  // a step smaller than 3 % (a table's legs 35 mm behind its apron at 1.75 m,
  // where 3 % is 52 mm), whose piece no one plane fits. On synthetic frames
  // recall 91.8 -> 92.6 % (a table leg's face 20 px wide at 1.77 m), mean
  // NEES 4.30 -> 4.26 (scored as until 2026-12-25, tests/planes_test.cpp);
  // on 7-Scenes frames 1 % more instructions.
  double residual_step_sigmas = 5;
  int residual_max_planes = 3;
  // A residual plane also needs its pixels to scatter about it as the noise
  // does (RMS distance / sigma_n), which a plane through two surfaces (a
  // leg's two faces) does not, and a width (sqrt(12) x its smaller in-plane
  // standard deviation, in pixels) with an inside: in a strip a few pixels
  // wide most pixels are edge pixels, whose depths mix both sides, and the
  // fit tilts towards the surface beside it. The normal is fitted without
  // the edge pixels (plane_residual.cpp), which took this from 12 px (a door
  // leaf's edge at 2 m, 10 px wide, was 4 deg off with NEES 80) to 8: a
  // table's apron 9 px tall at 1.75 m, 0.7 deg off; and, since the robust
  // refit keeps the normal of a strip whose width is within the noise
  // (robust_min_spread_noise below), to 6: a door leaf's edge 6.4 px wide at
  // 3.1 m, 5 deg off. (Narrower than that the tilt test refuses them.)
  double residual_max_normalised_rms = 1.1;
  double residual_min_width_px = 6;
  // Crease pieces (plane_dissolve.cpp): a segment under crease_piece_max_px
  // pixels whose pixels are, to crease_piece_explained of them, within the
  // refinement's gate of neighbouring segments of at least that size whose
  // planes meet it at an angle, two of them taking crease_piece_share each,
  // lies across a crease and is dissolved into them. 0: off. (On synthetic
  // frames: segments more than 10 deg off the plane they mostly lie on
  // 21 % -> 8 %, segments on two planes 22.5 % -> 9.5 %, recall unchanged.)
  int crease_piece_max_px = 2500;
  double crease_piece_explained = 0.9;
  double crease_piece_share = 0.2;
  double fine_min_valid_fraction = 0.5;
  // A fine-pass region becomes a candidate segment only when its normal's
  // standard error (independent pixels, about its narrower in-plane axis) is
  // within this: at 3.5-4.6 m a strip of wall a few cm wide fits a plane
  // 30-80 deg off the wall as well as the wall's. 0: off. (On synthetic
  // frames with the fine pass: segments more than 10 deg off their plane
  // 16.0 % -> 12.1 %, recall unchanged at 92.6 %.)
  double fine_max_tilt_deg = 3.0;
  // Step split (plane_step.cpp): within a segment of at least
  // step_min_segment_px pixels, 4 x 4 px blocks whose mean lies off the
  // segment's plane by more than step_seed_sigmas of their own standard
  // error (+ offset_floor_m) seed a part, grown over blocks beyond
  // step_grow_sigmas of the same sign; a part of at least min_pixels whose
  // mean is a step off the plane -- its surroundings on the plane, not a
  // warp -- becomes a segment of its own: a door frame or a bookcase back
  // 2 cm proud of its wall at 3.5 m, narrower than a cell and within one
  // pixel's noise of the wall. step_seed_sigmas 0: off.
  double step_seed_sigmas = 3.0;
  double step_grow_sigmas = 1.5;
  int step_min_segment_px = 8000;
  double step_max_part_fraction = 0.25;  // of the segment's pixels, at most
  // ... and across its border the block means fall by this share of its
  // offset within 12 px (a step; a real sensor's wobble falls gradually).
  double step_sharp_fraction = 0.6;
  // ... and its mean colour differs from its surroundings' by this much in
  // some channel (8-bit units). Without a colour image the step split is off.
  double step_colour_step = 16;
  // Step split of isolated parts (plane_step_isolated.cpp): a part that,
  // with its holes filled, touches no other block of its segment (a bookcase
  // back between its shelves) is tested by its offset and its colour against
  // the segment's blocks up to 36 px away, not by a sharp border.
  bool step_isolated = true;
  // A seed block is also at least this far off the plane: near the camera,
  // where a block's mean is known to a fraction of a mm, real sensors'
  // sub-centimetre terraces would otherwise seed parts everywhere.
  double step_min_m = 0.008;
  // Where a 4 x 4 block's mean is this uncertain (its standard error, m;
  // 4 mm is a Kinect beyond about 3 m), a block decides seeding and growth
  // by the mean of its 3 x 3 blocks of the segment instead (12 x 12 px, a
  // third of the error): a bookcase back 2 cm in front of its wall at 4 m is
  // 0.7 sigma per pixel and 1.3 sigma per block off the plane the two make
  // together, too few seeds to grow, but 4 sigma per neighbourhood. The
  // parts' offsets and tests still use the blocks themselves. On the
  // synthetic frames the over-segmentation falls from 3.3 to 1.6 %, the
  // planes' mean NEES from 4.37 to 4.30, and the intersection lines' from
  // 2.93 / 3.10 to 2.81 / 2.92 (direction / across); 0: off.
  double step_smooth_se_m = 0.004;
  // The (s1, s2, rho) covariance is the inverse information of independent
  // points times this (1 is the textbook value), plus the cluster-robust term
  // below. Depth error is spatially correlated (1/8 px disparity steps,
  // structured sensor error), so independent pixels overstate the
  // information: 8 makes the median NEES on synthetic ground truth match
  // its chi-square median (tests/planes_test.cpp; 10 before the border
  // cells entered the cluster-robust term, which now carries more of it).
  double covariance_inflation = 8.0;
  // The segments' own uncertainty in the coplanar-merge test (above) uses
  // this inflation: the merge was tuned with 10, and the covariance's fall to
  // 8 (the sandwich now carries more) should not change the segmentation
  // (at 8: 174 instead of 172 synthetic segments, 13 instead of 11 split
  // surfaces on ICL-NUIM).
  double merge_covariance_inflation = 10.0;
  // Add a cluster-robust (sandwich) covariance with the cells as clusters,
  // for segments with at least min_covariance_clusters clean cells (planes.cpp).
  bool cluster_covariance = true;
  int min_covariance_clusters = 4;
  // Crease pixels: a segment's pixels within pixel_distance_sigmas of a
  // candidate plane that meets it at a crease could belong to either, and
  // which ones a segment takes is decided by their noise. The covariance
  // adds crease_covariance * d d^T, d = the change of (s1, s2, rho) were
  // they left out of the fit (clusterCovariance() in plane_fit.cpp). 1, the
  // default since the crease pieces are dissolved: the mean NEES on
  // synthetic ground truth falls from 9.1 to 6.2 (tests/planes_test.cpp),
  // the segmentation unchanged. (Before the dissolve the recogniser then
  // accepted one more 7-Scenes unknown; now every recognition bar holds
  // with it: README, "Features".) 0: off.
  double crease_covariance = 1.0;
  // Before the covariance, the plane is refitted from its cells with Huber
  // weights: a cell (or a border cell's share) whose mean lies more than this
  // many of its standard errors off the plane is down-weighted (slivers of
  // neighbouring surfaces; see robustRefit() in plane_fit.cpp). 0: off.
  double robust_cluster_sigmas = 3.0;
  // That refit is a plain least-squares one, which cannot tell a strip's
  // width from its depth noise when the two are alike: a door leaf's edge 4
  // cm wide at 3.1 m (1 px of noise there is 1.7 cm along its normal) came
  // out 80 deg off, across the strip. When the refit's middle spread (its
  // second-smallest eigenvalue) is under this many times one pixel's noise
  // variance along the normal, the segment keeps its normal and refits its
  // offset only. 0: off.
  double robust_min_spread_noise = 3.0;
  DepthNoiseOptions noise;
  void Check() const;  // throws std::invalid_argument
};

struct PlaneSegment {
  Eigen::Vector3d n_camera = Eigen::Vector3d::UnitZ();  // unit, towards the camera
  double rho_m = 0;                                     // n . p = rho for points p on the plane
  Eigen::Vector3d centroid_camera_m = Eigen::Vector3d::Zero();
  int pixel_count = 0;
  double area_m2 = 0;
  // S_F: origin at the centroid, z-axis = n, x-axis = the principal in-plane
  // direction (largest spread), y = z x x. Columns are the axes in the camera frame.
  Eigen::Matrix3d R_camera_segment = Eigen::Matrix3d::Identity();
  // Covariance of (s1, s2, rho): the normal perturbed as n' ~ R (s1, s2, 1)
  // normalised, plus the offset (m^2 for rho; rad^2 for s1, s2).
  Eigen::Matrix3d cov_s1_s2_rho = Eigen::Matrix3d::Identity();
  // RMS of the pixels' plane distances in units of their sigma_n (1 when the
  // noise model is right and the surface is flat).
  double normalised_rms = 0;
  // u_min, v_min, u_max, v_max; single-candidate cells count with their full rectangle.
  Eigen::Vector4i bbox_px = Eigen::Vector4i::Zero();
};

struct PlaneSegmentation {
  std::vector<PlaneSegment> segments;
  cv::Mat labels;  // CV_32SC1, index into segments, -1 none
  // Diagnostics of the last run.
  int cells = 0, planar_cells = 0, regions = 0, merged_regions = 0;
};

class PlaneSegmenter {
 public:
  explicit PlaneSegmenter(const PinholeIntrinsics& K, const PlaneSegmenterOptions& options = {});
  // Segments `cloud` (its size should be K's; another size re-allocates the
  // buffers once). `out` is reused across frames: no per-pixel allocation.
  void run(const OrganizedCloud& cloud, PlaneSegmentation* out);
  // With the colour image registered to depth (CV_8UC3 BGR of the cloud's
  // size; empty or another size: ignored), a depth step within the noise is
  // taken as a surface boundary where the colour changes too (see colour_step).
  void run(const OrganizedCloud& cloud, const cv::Mat& color_bgr, PlaneSegmentation* out);

  const PlaneSegmenterOptions& options() const { return opt_; }
  const DepthNoiseModel& noise() const { return noise_; }

  // Moment sums of a point set (double: raw moments of ~1e5 points at a few
  // metres would lose the mm residuals in float).
  struct Sums {
    double n = 0;
    double s[3] = {0, 0, 0};
    double ss[6] = {0, 0, 0, 0, 0, 0};  // xx xy xz yy yz zz
    void add(const float* p) {
      const double x = p[0], y = p[1], z = p[2];
      n += 1, s[0] += x, s[1] += y, s[2] += z;
      ss[0] += x * x, ss[1] += x * y, ss[2] += x * z, ss[3] += y * y, ss[4] += y * z, ss[5] += z * z;
    }
    void add(const Sums& o) {
      n += o.n;
      for (int i = 0; i < 3; ++i) s[i] += o.s[i];
      for (int i = 0; i < 6; ++i) ss[i] += o.ss[i];
    }
    void subtract(const Sums& o) {
      n -= o.n;
      for (int i = 0; i < 3; ++i) s[i] -= o.s[i];
      for (int i = 0; i < 6; ++i) ss[i] -= o.ss[i];
    }
  };
  struct Fit {
    Eigen::Vector3d n, centroid, major;
    double rho = 0, rms = 0, lambda_mid = 0;  // lambda_mid: smaller in-plane variance
    bool ok = false;
  };
  // ray_noise_coeff2: (sigma_z / z^2)^2; > 0 removes the depth noise's bias
  // from the fit (see planes.cpp).
  static Fit fitPlane(const Sums& s, bool accurate, double ray_noise_coeff2 = 0);
  // RMS distance of the summed points to the plane n . p = rho.
  static double rmsToPlane(const Sums& s, const Eigen::Vector3d& n, double rho);

 private:
  void resize(int width, int height);
  // A grid of square cells and their fits; the coarse one covers the image,
  // the fine one the pixels the coarse segments leave (plane_fine.cpp).
  struct CellGrid {
    int nx = 0, ny = 0, size_px = 0;
    std::vector<Sums> sums;
    std::vector<Fit> fit;
    std::vector<uint8_t> planar;
    std::vector<int> region;  // -1 none
    void resize(int width, int height, int cell_px);
  };
  void computeCells(const OrganizedCloud& cloud);
  void growRegions(CellGrid& grid);
  void mergeRegions(const CellGrid& grid, int gap_cells);
  void splitRegions();
  bool wereSplit(int root_a, int root_b);  // one was split off the other (never re-merged)
  void refinePixels(const OrganizedCloud& cloud, PlaneSegmentation* out);
  void addWeighted(const Sums& points, int segment, double sign = 1);  // into seg_weighted_[segment] (-1: out)
  double weightAt(const Sums& points, int segment) const;              // 1 / sigma^2 at their centroid
  void finePass(const OrganizedCloud& cloud, PlaneSegmentation* out);
  void fineCells(const OrganizedCloud& cloud, PlaneSegmentation* out);
  void finePixels(const OrganizedCloud& cloud, PlaneSegmentation* out);
  // Lists candidate s in coarse_fine_segments_ of the 3 x 3 coarse cells
  // around (kx, ky), for mergeCoplanar()'s neighbourhood (plane_fine.cpp).
  void listAroundCoarseCell(int kx, int ky, int s);
  // Takes points m of coarse cell c out of candidate L: its moments and the
  // cell's cluster of it (cell_inliers_, or its part among cell_parts_[0,
  // parts_end)). For pixels another candidate takes over (plane_step.cpp).
  void takeCellSums(int L, int c, const Sums& m, size_t parts_end);
  void residualPass(const OrganizedCloud& cloud, PlaneSegmentation* out);  // plane_residual.cpp
  int residualRoot(int pixel);
  // residualPass(): per 4 x 4 block its free pixels, their depth sum, its
  // piece (union-find); the large pieces and their free pixels. The counts
  // and sums are kept by the passes that leave a valid pixel in no segment
  // (refinePixels(), the fine pass, dissolveCreasePieces()) as they do, so
  // the residual pass needs no scan of the labels of its own (it cost most
  // of the pass on real frames: memory, not arithmetic).
  static constexpr int kResidualBlock = 4;
  int residual_bw_ = 0, residual_bh_ = 0;  // blocks across and down (0: not counting)
  void startFreeCounts();
  void countFree(int u, int v, float z, int sign = 1) {
    const int bx = u / kResidualBlock, by = v / kResidualBlock;
    if (bx >= residual_bw_ || by >= residual_bh_) return;  // (also when not counting)
    const size_t k = size_t(by) * size_t(residual_bw_) + size_t(bx);
    residual_count_[k] += sign;
    residual_zsum_[k] += float(sign) * z;
  }
  // countFree() for the pixels u of row v in [u_begin, u_end) that take(u)
  // accepts (valid ones only; row: the row's points), summed per block in
  // registers first: one add to each block's count, not a chain through
  // memory per pixel.
  template <class Take>
  void countFreeRun(const float* row, int u_begin, int u_end, int v, Take&& take) {
    if (v / kResidualBlock >= residual_bh_) return;
    u_end = std::min(u_end, residual_bw_ * kResidualBlock);
    int* cnt = residual_count_.data() + size_t(v / kResidualBlock) * size_t(residual_bw_);
    float* zs = residual_zsum_.data() + size_t(v / kResidualBlock) * size_t(residual_bw_);
    for (int u0 = u_begin; u0 < u_end;) {
      const int bx = u0 / kResidualBlock, u1 = std::min(u_end, (bx + 1) * kResidualBlock);
      int n = 0;
      float z = 0;
      for (int u = u0; u < u1; ++u)
        if (take(u)) ++n, z += row[3 * u + 2];
      cnt[bx] += n, zs[bx] += z;
      u0 = u1;
    }
  }
  std::vector<int> residual_parent_, residual_count_, residual_piece_px_, residual_pieces_, residual_px_,
      residual_start_, residual_fill_;
  std::vector<float> residual_zsum_;
  std::vector<uint8_t> residual_small_;
  std::vector<std::pair<int, int>> residual_taken_;  // (candidate * cells + cell, pixel) a residual plane took from
  void dissolveCreasePieces(const OrganizedCloud& cloud, PlaneSegmentation* out);  // plane_dissolve.cpp
  // dissolveCreasePieces(): a piece's pixels (v * width + u), the neighbour
  // each goes to (-1 none), and (coarse cell, index) of those that go.
  std::vector<int> piece_pixels_;
  std::vector<int8_t> piece_best_;
  std::vector<std::pair<int, int>> piece_cells_;
  std::vector<int> piece_cell_start_, piece_cell_fill_, piece_cell_list_;  // per candidate its coarse cells
  void splitSteps(const OrganizedCloud& cloud, const cv::Mat& color_bgr, PlaneSegmentation* out);
  // splitSteps(): a part's pixels that move into step_moved_px_; then all
  // of them to a new candidate on the segment's plane moved by offset_m.
  void collectStepPixels(const OrganizedCloud& cloud, const PlaneSegmentation& out, int segment, int part,
                         double offset_m);
  void moveStepPixels(const OrganizedCloud& cloud, PlaneSegmentation* out, int segment, double offset_m);
  void fitCell(CellGrid& grid, size_t cell);  // its plane and whether it is planar
  void finalFit(PlaneSegmentation* out);
  void clusterCovariance(PlaneSegmentation* out);
  void clusterMoments(int candidate, const Sums& in, const PlaneSegmentation& out);  // into clusters_
  void robustRefit(PlaneSegmentation* out);
  void fitSegment(int s, PlaneSegment* seg);
  bool mergeCoplanar(PlaneSegmentation* out);  // true when segments merged (labels then need seg_remap_)
  double sigmaAlong(const Eigen::Vector3d& p, const Eigen::Vector3d& n) const;
  // Standard error (rad) of the normal of a fit to `count` independent
  // points with noise sigma_n along it, about its narrower in-plane axis
  // (the grow_angle_sigmas test, the fine pass's fine_max_tilt_deg).
  static double normalStdErrRad(double sigma_n, double count, const Fit& f) {
    return sigma_n / std::sqrt(std::max(count * f.lambda_mid, 1e-12));
  }
  // A cell whose points lie, on average, well behind both planes: the two
  // are seen through a gap there (two cabinets with the wall between them),
  // not one surface behind an occluder. Merging does not bridge such cells.
  bool seeThrough(size_t cell, const Eigen::Vector3d& n_a, double rho_a, const Eigen::Vector3d& n_b,
                  double rho_b) const;
  double offsetTolerance(const Fit& region, double region_points, const Eigen::Vector3d& centroid, double points,
                         double model_fraction) const;
  Eigen::Vector4d cellColour(int cell) const;  // B, G, R, 1 (zero without colour)
  double modelFraction(const Eigen::Vector4d& a, const Eigen::Vector4d& b, const Eigen::Vector4d& region) const;
  void computeCellColours(const cv::Mat& color_bgr);
  int findRoot(int r);

  PinholeIntrinsics K_;
  PlaneSegmenterOptions opt_;
  DepthNoiseModel noise_;
  int width_ = 0, height_ = 0;
  double ray_noise2_ = 0;
  cv::Mat cell_colour_;  // CV_8UC3 cells_y x cells_x mean colours
  bool have_colour_ = false;

  // Per cell.
  CellGrid coarse_, fine_;
  std::vector<int> fine_candidates_;  // per fine cell: count, then up to 9 new segment ids
  // Per coarse cell: up to 3 fine-pass segments in its 3 x 3 neighbourhood
  // (count first), so mergeCoplanar() sees them as neighbours.
  std::vector<int> coarse_fine_segments_;
  std::vector<std::pair<int, int>> split_pairs_;  // (split-off region, region it left)
  std::vector<int> region_first_, region_fill_, region_cell_list_;  // splitRegions(): cells by region
  std::vector<uint8_t> cell_outlier_;
  std::vector<uint8_t> seg_small_;  // candidates below min_pixels (fineCells())
  std::vector<int> cell_order_;
  std::vector<int> queue_;
  int coarse_segment_count_ = 0;  // candidates from coarse regions (before the fine pass's)
  int residual_first_ = 0;        // the residual pass's first candidate
  // splitSteps(): per 4 x 4 px block its single candidate (-1: none or
  // mixed), valid count, point sum, mean residual and its standard error,
  // and its part (-1 none); per coarse cell the moved pixels' sums.
  std::vector<int> step_label_, step_count_, step_part_;
  // Isolated parts: blocks their fill added; per block the fill (and the
  // hole search) that last marked it.
  std::vector<int> step_fill_blocks_, step_mark_, step_hole_, step_hole_queue_;
  int step_mark_epoch_ = 0, step_hole_epoch_ = 0;
  // A block of the segment in no part and no fill being tested.
  bool isStepBase(int x, int y, int segment) const;
  // The pixels of a part's segment `ring` blocks from its blocks (and fill)
  // and their mean residual.
  void stepRing(int part, int ring, double* pixels, double* mean_r) const;
  // The largest channel difference of mean colour between a part (with its
  // fill) and its segment's blocks `ring` blocks from it.
  double stepColourDiff(const cv::Mat& color_bgr, int part, int ring) const;
  // A part the ordinary step tests rejected: filled and, if isolated, tested
  // by offset, jump and colour; on success its fill joins it and *offset_m,
  // *pixels are the filled part's.
  bool isolatedStep(const cv::Mat& color_bgr, int part, double* offset_m, double* pixels);
  std::vector<uint8_t> step_big_cell_;  // per coarse cell: a large segment is a candidate
  struct StepPart {
    int segment = -1, begin = 0, end = 0;  // its blocks: queue_[begin, end)
    int fill_begin = 0, fill_end = 0;      // and step_fill_blocks_[fill_begin, fill_end) (isolated parts)
    double sign = 1, pixels = 0, sum_r = 0, var_sum = 0;
  };
  std::vector<StepPart> step_parts_;
  std::vector<float> step_sum_, step_r_, step_se_;
  std::vector<float> step_dec_r_, step_dec_se_;  // what seeding and growth go by (step_smooth_se_m)
  std::vector<float> step_resid_;  // pixel residuals in a part's window (NaN: not the segment's)
  std::vector<Sums> step_moved_;
  std::vector<int> step_moved_px_;  // v * width + u
  std::vector<int> step_parent_;     // per candidate: the segment a step split off, -1 none
  bool isStepCandidate(int c) const { return c >= 0 && size_t(c) < step_parent_.size() && step_parent_[size_t(c)] >= 0; }
  // Per region (at most one per cell).
  std::vector<Sums> region_sums_;
  std::vector<Fit> region_fit_;
  std::vector<Eigen::Vector4d, Eigen::aligned_allocator<Eigen::Vector4d>> region_colour_;  // B, G, R sums, cells
  std::vector<int> region_parent_;  // union-find for merging
  std::vector<int> region_cells_;
  std::vector<int> region_segment_;     // root region -> output segment, -1 none
  std::vector<uint8_t> cell_interior_;  // see refinePixels()
  std::vector<Sums> cell_aux_;          // single-candidate cells: rejected (interior) or accepted pixels
  std::vector<int> cell_candidates_;    // per cell: count, then up to 9 segment ids
  std::vector<Sums> cell_inliers_;      // single-candidate cells: their inliers' sums
  std::vector<uint16_t> cell_used_;     // bit i: candidate i + 1 took pixels of this cell
  // Per output segment candidate, pass accumulators.
  std::vector<int> seg_origin_;  // kept segment -> candidate index
  struct Weighted {
    double w = 0, wp[3] = {0, 0, 0}, wpp[6] = {0, 0, 0, 0, 0, 0}, z3 = 0, s[3] = {0, 0, 0};
    int count = 0, u0 = 0, v0 = 0, u1 = 0, v1 = 0;
    // The weighted moments of its crease pixels (within the noise of a
    // candidate plane that is not parallel), a subset of the above.
    double crease_w = 0, crease_wp[3] = {0, 0, 0}, crease_wpp[6] = {0, 0, 0, 0, 0, 0};
  };
  std::vector<Weighted> seg_weighted_;
  std::vector<Fit> seg_fit_;
  // Per kept segment: information of (s1, s2, rho), the sandwich's meat, the
  // weight and number of its clean cells.
  std::vector<Eigen::Matrix3d> seg_info_, seg_meat_, seg_info_inv_;
  std::vector<double> seg_cluster_w_;
  std::vector<int> seg_clusters_;
  std::vector<int> seg_adjacent_, seg_merge_parent_, seg_merge_index_;  // mergeCoplanar()
  std::vector<double> seg_colour_;  // mergeCoplanar(): per segment B, G, R sums and the cell count
  // Compact copy of the candidate planes for the per-pixel loop; the noise
  // variance along n at p is z^2 (a (n.p)^2 + b) (DepthNoiseModel::varianceAlong
  // without its division).
  struct PixelPlane {
    double nx, ny, nz, rho, a, b;
  };
  std::vector<PixelPlane> pixel_planes_;
  PixelPlane pixelPlane(const Fit& fit) const;
  // One cell's pixels per candidate (at most 9): plain sums and the
  // bounding box, added to seg_weighted_ by flushCandidates() at the cell's end.
  struct CandidateSums {
    Sums sums[9];
    Sums crease[9];  // the crease pixels among them (or among the home candidate's)
    int u0[9], v0[9], u1[9], v1[9];
    void reset(int n);
    void add(int i, int u, int v, const float* p) {
      sums[i].add(p);
      u0[i] = std::min(u0[i], u), u1[i] = std::max(u1[i], u), v0[i] = std::min(v0[i], v), v1[i] = std::max(v1[i], v);
    }
  };
  // cand: count, then segment ids; cell: the coarse cell, -1 for a fine one.
  void flushCandidates(const CandidateSums& acc, const int* cand, int cell);
  // The same sums kept per (cell, candidate) for the cluster-robust
  // covariance: the cells of several candidates are the segments' borders,
  // where slivers of neighbouring surfaces sit (clusterCovariance()).
  struct CellPart {
    int segment;  // candidate index (before finalFit()'s renumbering)
    Sums sums;
    int cell = -1;  // coarse cell (-1: a fine-pass cell)
  };
  std::vector<CellPart> cell_parts_;
  // clusterCovariance(): every (cell, segment) cluster of the kept segments,
  // its raw moments [sum p p^T, sum p; sum p^T, n] and one pixel's variance
  // along the normal at its mean; robustRefit()'s weighted moments.
  struct Cluster {
    Eigen::Matrix4d M;
    double var = 0;
    int segment = -1;
    EIGEN_MAKE_ALIGNED_OPERATOR_NEW
  };
  std::vector<Cluster, Eigen::aligned_allocator<Cluster>> clusters_;
  std::vector<Eigen::Matrix4d, Eigen::aligned_allocator<Eigen::Matrix4d>> seg_robust_;
  std::vector<uint8_t> seg_outlying_;  // robustRefit(): the segment has a cell off its plane
  std::vector<int> seg_remap_;
};

}  // namespace facet::features
