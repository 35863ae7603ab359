// 3-D line segments against the synthetic generator's exact ground truth
// (full Kinect noise, 640 x 480): accuracy and covariance calibration of the
// intersection, occluding and colour lines. The hand-built cases and the
// degenerate inputs are in lines_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/features/lines.h"
#include "core/features/planes.h"
#include "core/point_cloud.h"
#include "core/synth/dataset.h"
#include "core/synth/sensor.h"
#include "options_from_env.h"
#include "synth_world.h"
#include "test_stats.h"

using namespace facet;
using namespace facet::features;
using namespace facet::test;

namespace {

// The ground-truth surfaces seen in the 5 x 5 window around pixel x: an
// occluding edge lies on one of them (at a box's silhouette edge on the side
// face, 1-2 px wide, rather than the front face), so its error is the
// distance to the nearest of their planes. Near side or not is checked
// separately (SyntheticFramesAgainstGroundTruth, near_side).
std::vector<int> surfacesAround(const synth::SensorFrame& f, const Eigen::Vector2f& x) {
  std::vector<int> out;
  const int u0 = int(std::lround(x.x())), v0 = int(std::lround(x.y()));
  for (int v = v0 - 2; v <= v0 + 2; ++v)
    for (int u = u0 - 2; u <= u0 + 2; ++u) {
      if (u < 0 || v < 0 || u >= f.labels.cols || v >= f.labels.rows) continue;
      const int g = f.labels.at<int32_t>(v, u);
      if (g >= 0 && f.depth_true_m.at<float>(v, u) > 0 && std::find(out.begin(), out.end(), g) == out.end())
        out.push_back(g);
    }
  return out;
}
// The nearest true depth in the 3 x 3 window (0 when there is none).
float nearestDepthAround(const synth::SensorFrame& f, const Eigen::Vector2f& x) {
  float best = 0;
  const int u0 = int(std::lround(x.x())), v0 = int(std::lround(x.y()));
  for (int v = v0 - 1; v <= v0 + 1; ++v)
    for (int u = u0 - 1; u <= u0 + 1; ++u) {
      if (u < 0 || v < 0 || u >= f.labels.cols || v >= f.labels.rows) continue;
      const float z = f.depth_true_m.at<float>(v, u);
      if (z > 0 && (best == 0 || z < best)) best = z;
    }
  return best;
}

Eigen::Matrix<double, 3, 2> basisOrthogonalTo(const Eigen::Vector3d& d) {
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = d.unitOrthogonal();
  B.col(1) = d.cross(B.col(0)).normalized();
  return B;
}

}  // namespace

TEST(LineExtractor, SyntheticFramesAgainstGroundTruth) {
  const test::SynthWorld& w = test::synthWorld();
  synth::SensorModel s;  // 640 x 480, full noise
  const BackProjector bp(calibrationFor(s.K, s.depth_units_per_m));
  const features::FeatureExtractorOptions options = featureOptionsFromEnv();  // the defaults, or FACET_PLANES_SET's
  PlaneSegmenter seg(s.K, options.planes);
  LineExtractorOptions with_colour = options.lines;
  with_colour.colour_edges = true;
  LineExtractor lx(s.K, options.lines), lxc(s.K, with_colour);
  OrganizedCloud cloud;
  PlaneSegmentation planes;
  LineSet out, out_c;
  cv::Mat gray;

  std::map<LineType, int> count;
  int frames = 0, snapped = 0, unmapped = 0, parallel = 0, occ_checked = 0, occ_near = 0;
  std::vector<double> int_dir_deg, int_pos_mm, int_dir_nees, int_end_nees;
  // Direction NEES of the lines whose two planes' normals are both within
  // their 99 % bound of the GT normal (2 DoF NEES <= 9.21), and of the rest:
  // does the propagation hold where its input does?
  std::vector<double> int_dir_nees_planes_ok, int_dir_nees_planes_off;
  auto normalNees = [](const PlaneSegment& seg, const Eigen::Vector3d& n_gt) {  // 2 DoF, of (s1, s2)
    const Eigen::Vector3d n_F = seg.R_camera_segment.transpose() * n_gt;         // ~ (s1, s2, 1)
    const Eigen::Vector2d e(n_F.x() / n_F.z(), n_F.y() / n_F.z());
    return e.dot(seg.cov_s1_s2_rho.topLeftCorner<2, 2>().inverse() * e);
  };
  std::vector<double> occ_mm, occ_snapped_mm, occ_free_mm, occ_tilt_deg, occ_nees_snapped, occ_nees_free,
      col_mm;
  // Every place of the building, looking along its own yaw and 0.6 rad to
  // either side: 39 views of offices, kitchens, living rooms, corridors.
  const int places = int(w.plan.places.size());
  for (int view = 0; view < 3 * (places - 1); ++view) {
    const synth::Place& pl = w.plan.places[size_t(1 + view / 3)];
    const float yaw = pl.yaw_rad + 0.6f * float(view % 3 == 1) - 0.6f * float(view % 3 == 2);
    const synth::SensorFrame f = synth::renderSensorFrame(
        w.scene, w.bvh, synth::cameraPose(pl.position_m, yaw, pl.pitch_rad), s, uint64_t(100 + view), 2);
    bp.run(f.depth_raw, &cloud);
    // With the colour image, as FeatureExtractor runs it: the step split
    // (a bookcase back 2 cm proud of its wall) needs colour and is off
    // without it, so these figures would not be the pipeline's planes.
    seg.run(cloud, std::getenv("FACET_PLANES_NO_COLOUR") ? cv::Mat() : f.color_bgr, &planes);
    cv::cvtColor(f.color_bgr, gray, cv::COLOR_BGR2GRAY);
    lx.run(cloud, planes, gray, &out);
    lxc.run(cloud, planes, gray, &out_c);
    ++frames;
    std::map<int, synth::VisiblePlane> gt;
    for (const synth::VisiblePlane& p : f.planes) gt[p.surface] = p;
    // Coplanar GT surfaces (a wall split round a door) are one plane: each
    // surface maps to the first of its plane's surfaces. Coplanar means the
    // same plane to float precision (0.1 deg, 0.5 mm): surfaces a few mm
    // apart (a monitor's screen and its bezel, 3.5 mm; faces of furniture
    // parts 2-5 mm apart) are distinct planes, which segments near the camera
    // resolve to a tenth of a mm: scored against the wrong one of them, a
    // correct crease read as 5 mm (15 sigma) off. (With 5 mm, as before, the
    // across-line NEES mean was 3.88 instead of 3.10, before the step
    // smoothing.)
    std::map<int, int> group;
    for (const synth::VisiblePlane& p : f.planes) {
      group[p.surface] = p.surface;
      for (const synth::VisiblePlane& q : f.planes) {
        if (q.surface >= p.surface) break;
        if (p.normal_camera.dot(q.normal_camera) > std::cos(0.1 * M_PI / 180) &&
            std::abs(p.offset_m - q.offset_m) < 0.0005) {
          group[p.surface] = group[q.surface];
          break;
        }
      }
    }
    // Segment -> GT plane by majority of its pixels (at least half).
    const int S = int(planes.segments.size());
    std::vector<std::map<int, int>> votes(static_cast<size_t>(S));
    for (int v = 0; v < s.K.height; ++v)
      for (int u = 0; u < s.K.width; ++u) {
        const int l = planes.labels.at<int32_t>(v, u), g = f.labels.at<int32_t>(v, u);
        if (l >= 0 && g >= 0 && group.count(g)) ++votes[size_t(l)][group[g]];
      }
    std::vector<int> seg_gt(size_t(S), -1);
    for (int l = 0; l < S; ++l)
      for (auto [g, c] : votes[size_t(l)])
        if (c >= 0.5 * planes.segments[size_t(l)].pixel_count) seg_gt[size_t(l)] = g;

    for (const LineSegment3D& l : out.lines) {
      ++count[l.type];
      ASSERT_TRUE(l.p0_camera_m.allFinite() && l.p1_camera_m.allFinite());
      ASSERT_NEAR(l.direction_camera.norm(), 1.0, 1e-9);
      ASSERT_NEAR((l.p1_camera_m - l.p0_camera_m).norm(), l.length_m, 1e-9);
      ASSERT_TRUE(l.cov_p0_m2.determinant() > 0 && l.cov_p1_m2.determinant() > 0 &&
                  l.cov_direction_rad2.determinant() > 0);
      if (l.type == LineType::kIntersection) {
        const int ga = seg_gt[size_t(l.segment_a)], gb = seg_gt[size_t(l.segment_b)];
        if (ga < 0 || gb < 0) {  // a segment spanning several GT planes
          ++unmapped;
          continue;
        }
        const Eigen::Vector3d na = gt[ga].normal_camera.cast<double>(),
                              nb = gt[gb].normal_camera.cast<double>();
        Eigen::Vector3d d_gt = na.cross(nb);
        if (d_gt.norm() < std::sin(5 * M_PI / 180)) {  // parallel GT planes: a false crease
          ++parallel;
          continue;
        }
        d_gt.normalize();
        if (d_gt.dot(l.direction_camera) < 0) d_gt = -d_gt;
        int_dir_deg.push_back(angleDeg(l.direction_camera, d_gt));
        // Direction NEES in the documented tangent basis: d_gt ~ d + B delta.
        const Eigen::Matrix<double, 3, 2> B = directionTangentBasis(l);
        const Eigen::Vector2d delta = B.transpose() * d_gt / l.direction_camera.dot(d_gt);
        int_dir_nees.push_back(delta.dot(l.cov_direction_rad2.inverse() * delta));
        const bool planes_ok = normalNees(planes.segments[size_t(l.segment_a)], na) <= 9.21 &&
                               normalNees(planes.segments[size_t(l.segment_b)], nb) <= 9.21;
        (planes_ok ? int_dir_nees_planes_ok : int_dir_nees_planes_off).push_back(int_dir_nees.back());
        // Endpoints across the GT line (their position along it is not known).
        Eigen::Matrix3d M;
        M.row(0) = na.transpose(), M.row(1) = nb.transpose(), M.row(2) = d_gt.transpose();
        const Eigen::Vector3d o = M.inverse() * Eigen::Vector3d(gt[ga].offset_m, gt[gb].offset_m, 0);
        const Eigen::Matrix<double, 3, 2> P = basisOrthogonalTo(d_gt);
        for (const auto& [p, C] :
             {std::pair{l.p0_camera_m, l.cov_p0_m2}, std::pair{l.p1_camera_m, l.cov_p1_m2}}) {
          const Eigen::Vector2d e = P.transpose() * (p - o);
          int_pos_mm.push_back(1e3 * e.norm());
          int_end_nees.push_back(e.dot((P.transpose() * C * P).inverse() * e));
        }
        // FACET_LINES_NEES=1: each crease's NEES and its planes, to find the tail.
        if (std::getenv("FACET_LINES_NEES")) {
          const PlaneSegment &A = planes.segments[size_t(l.segment_a)], &B = planes.segments[size_t(l.segment_b)];
          std::printf("crease view %d: direction NEES %.1f, ends %.1f %.1f (%.1f %.1f mm); planes %d px %.2f deg "
                      "off (NEES %.1f), %d px %.2f deg off (NEES %.1f), z %.2f m\n",
                      view, int_dir_nees.back(), int_end_nees[int_end_nees.size() - 2], int_end_nees.back(),
                      int_pos_mm[int_pos_mm.size() - 2], int_pos_mm.back(), A.pixel_count, angleDeg(A.n_camera, na),
                      normalNees(A, na), B.pixel_count, angleDeg(B.n_camera, nb), normalNees(B, nb),
                      0.5 * (l.p0_camera_m.z() + l.p1_camera_m.z()));
        }
      } else if (l.type == LineType::kOccluding) {
        snapped += l.segment_a >= 0;
        // Near side: the midpoint at the nearest true depth around it (within
        // 3 sigma_z plus 1 %), not at the far one.
        const Eigen::Vector3d mid = 0.5 * (l.p0_camera_m + l.p1_camera_m);
        const Eigen::Vector2f mid_px = 0.5f * (l.p0_px + l.p1_px);
        const float z_near = nearestDepthAround(f, mid_px);
        if (z_near > 0) {
          ++occ_checked;
          occ_near += std::abs(mid.z() - z_near) < 3 * lx.noise().sigmaZ(z_near) + 0.01 * z_near;
        }
        double tilt = 90;
        for (int g : surfacesAround(f, mid_px))
          tilt = std::min(
              tilt,
              std::asin(std::min(1.0, std::abs(gt[g].normal_camera.cast<double>().dot(l.direction_camera)))) *
                  kRadToDeg);
        if (tilt < 90) occ_tilt_deg.push_back(tilt);
        for (const auto& [p, x, C] : {std::tuple{l.p0_camera_m, l.p0_px, l.cov_p0_m2},
                                      std::tuple{l.p1_camera_m, l.p1_px, l.cov_p1_m2}}) {
          int g = -1;
          double e = 0;
          for (int h : surfacesAround(f, x)) {
            const double eh = gt[h].normal_camera.cast<double>().dot(p) - gt[h].offset_m;
            if (g < 0 || std::abs(eh) < std::abs(e)) g = h, e = eh;
          }
          if (g < 0) continue;
          const Eigen::Vector3d n = gt[g].normal_camera.cast<double>();
          occ_mm.push_back(1e3 * std::abs(e));
          (l.segment_a >= 0 ? occ_snapped_mm : occ_free_mm).push_back(1e3 * std::abs(e));
          (l.segment_a >= 0 ? occ_nees_snapped : occ_nees_free).push_back(e * e / n.dot(C * n));
          // FACET_LINES_OCC=1: the endpoints beyond the 99 % bound (n.ray near 0: a
          // surface seen edge-on, where the lateral position is the error).
          if (std::getenv("FACET_LINES_OCC") && e * e / n.dot(C * n) > 6.63)
            std::printf("occluding view %d %s: NEES %.1f, %.1f mm off (sigma %.2f mm), z %.2f m, px (%.0f %.0f), "
                        "%.0f px long, segment %d (%d px), GT surface %d, n.ray %.3f\n",
                        view, l.segment_a >= 0 ? "snapped" : "free", e * e / n.dot(C * n), 1e3 * e,
                        1e3 * std::sqrt(n.dot(C * n)), p.z(), x.x(), x.y(), (l.p1_px - l.p0_px).norm(),
                        l.segment_a, l.segment_a >= 0 ? planes.segments[size_t(l.segment_a)].pixel_count : 0, g,
                        n.dot(p.normalized()));
        }
      }
    }
    for (const LineSegment3D& l : out_c.lines) {
      if (l.type != LineType::kColour) continue;
      ++count[l.type];
      const int g = seg_gt[size_t(l.segment_a)];
      if (g < 0) continue;
      for (const Eigen::Vector3d& p : {l.p0_camera_m, l.p1_camera_m})
        col_mm.push_back(1e3 * std::abs(gt[g].normal_camera.cast<double>().dot(p) - gt[g].offset_m));
    }
  }
  const int n_int = int(int_dir_deg.size()) + unmapped + parallel;
  std::printf(
      "lines per frame over %d frames: occluding %.1f (%.0f %% snapped onto a plane), intersection %.1f, "
      "colour (when on) %.1f\n",
      frames, double(count[LineType::kOccluding]) / frames,
      100.0 * snapped / std::max(count[LineType::kOccluding], 1),
      double(count[LineType::kIntersection]) / frames, double(count[LineType::kColour]) / frames);
  std::printf(
      "intersections: direction error median %.2f deg p90 %.2f deg; endpoint to GT line median %.1f mm "
      "p90 %.1f mm; of %d: %zu on two GT planes, %d on a segment spanning several, %d between parallel "
      "GT planes\n",
      median(int_dir_deg), percentile(int_dir_deg, 0.9), median(int_pos_mm), percentile(int_pos_mm, 0.9),
      n_int, int_dir_deg.size(), unmapped, parallel);
  std::printf(
      "  NEES (2 DoF: mean 2, median 1.39, 1 %% beyond 9.21): direction mean %.2f median %.2f, %.1f %% "
      "beyond; endpoint across the line mean %.2f median %.2f, %.1f %% beyond\n",
      mean(int_dir_nees), median(int_dir_nees), 100 * beyond99(int_dir_nees, 2), mean(int_end_nees),
      median(int_end_nees), 100 * beyond99(int_end_nees, 2));
  std::printf(
      "  direction NEES of the %zu lines whose two planes' normals are within their 99 %% bound: mean %.2f "
      "median %.2f; of the %zu others: mean %.1f median %.2f\n",
      int_dir_nees_planes_ok.size(), mean(int_dir_nees_planes_ok), median(int_dir_nees_planes_ok),
      int_dir_nees_planes_off.size(), mean(int_dir_nees_planes_off), median(int_dir_nees_planes_off));
  std::printf(
      "occluding: endpoint to the true surface median %.1f mm p90 %.1f mm (snapped %.1f / %.1f, "
      "unsnapped %.1f / %.1f); direction out of that plane median %.2f deg p90 %.2f deg; on the near "
      "side %.1f %% of %d\n",
      median(occ_mm), percentile(occ_mm, 0.9), median(occ_snapped_mm), percentile(occ_snapped_mm, 0.9),
      median(occ_free_mm), percentile(occ_free_mm, 0.9), median(occ_tilt_deg), percentile(occ_tilt_deg, 0.9),
      100.0 * occ_near / std::max(occ_checked, 1), occ_checked);
  std::printf(
      "  NEES along the GT normal (1 DoF: mean 1, median 0.45, 1 %% beyond 6.63): snapped mean %.2f median "
      "%.2f, %.1f %% beyond; unsnapped mean %.2f median %.2f, %.1f %% beyond\n",
      mean(occ_nees_snapped), median(occ_nees_snapped), 100 * beyond99(occ_nees_snapped, 1),
      mean(occ_nees_free), median(occ_nees_free), 100 * beyond99(occ_nees_free, 1));
  std::printf("colour: endpoint to the GT plane median %.1f mm p90 %.1f mm over %zu endpoints\n",
              median(col_mm), percentile(col_mm, 0.9), col_mm.size());

  // What is achieved (see the printout), with margins, so a regression fails.
  ASSERT_EQ(frames, 39);
  EXPECT_GE(count[LineType::kOccluding], 12 * frames);    // measured 18.6 per frame
  EXPECT_GE(count[LineType::kIntersection], 8 * frames);  // 10.1
  EXPECT_GE(count[LineType::kColour], 15 * frames);       // 27.7
  EXPECT_GE(snapped, count[LineType::kOccluding] / 6);    // 27 %
  ASSERT_GT(int_dir_deg.size(), 200u);                    // 353
  EXPECT_LE(median(int_dir_deg), 0.3);                    // 0.08 deg
  EXPECT_LE(percentile(int_dir_deg, 0.9), 3.0);           // 1.21 deg
  EXPECT_LE(median(int_pos_mm), 4.0);                     // 1.3 mm
  EXPECT_LE(percentile(int_pos_mm, 0.9), 30.0);           // 12.1 mm
  EXPECT_LE(parallel, n_int / 8);                         // 4 of 385
  EXPECT_LE(median(occ_mm), 2.0);                         // 1.0 mm
  EXPECT_LE(percentile(occ_mm, 0.9), 10.0);               // 5.1 mm
  EXPECT_LE(median(occ_snapped_mm), 1.0);                 // 0.4 mm
  EXPECT_LE(median(occ_tilt_deg), 0.6);                   // 0.27 deg
  EXPECT_LE(percentile(occ_tilt_deg, 0.9), 4.0);          // 1.71 deg
  EXPECT_GE(occ_near, occ_checked * 97 / 100);            // 99.6 %
  EXPECT_LE(median(col_mm), 1.0);                         // 0.1 mm (the plane's own error)
  // Covariances: medians within a factor 2.5 of the ideal (3.5 for the
  // intersection directions, which the planes' crease term widens: 0.59 ->
  // 0.43; see LineExtractorOptions::plane_covariance_inflation); the tails
  // are heavy (segments spanning two surfaces bias planes beyond their
  // covariance), so the share beyond the 99 % bound is only bounded.
  EXPECT_GT(median(int_dir_nees), 1.39 / 3.5);  // 0.43
  EXPECT_LT(median(int_dir_nees), 1.39 * 2.5);
  EXPECT_GT(median(int_end_nees), 1.39 / 2.5);  // 0.59
  EXPECT_LT(median(int_end_nees), 1.39 * 2.5);
  EXPECT_GT(median(occ_nees_free), 0.45 / 2.5);  // 0.26
  EXPECT_LT(median(occ_nees_free), 0.45 * 2.5);
  EXPECT_LT(beyond99(occ_nees_free, 1), 0.06);      // 1.2 %
  EXPECT_GT(median(occ_nees_snapped), 0.45 / 2.5);  // 0.22
  EXPECT_LT(median(occ_nees_snapped), 0.45 * 2.5);
  EXPECT_LT(beyond99(occ_nees_snapped, 1), 0.10);  // 1.9 %
  // The bar for the occluding end points (1 DoF: mean within
  // 0.7-1.5): 0.82 unsnapped, 1.35 snapped. Without the outline's shared
  // lateral uncertainty (LineExtractorOptions::outline_sigma_px = 0) 1.53 and
  // 1.75: long edges of surfaces seen nearly edge-on (n.ray ~ 0.02), where a
  // third of a pixel sideways is millimetres along the normal. The snapped
  // mean's rest is the planes' tail (view 37: a line snapped onto a wall
  // 18 mm behind the surface it lies on, NEES 110 and 176). An unsnapped
  // edge's end points lie within its depth inliers' extent: a chain that ran
  // on past a bend got an end point 15 cm off every surface with a 0.7 mm
  // sigma (NEES 40 000, the unsnapped mean 39).
  EXPECT_GT(mean(occ_nees_free), 0.7);
  EXPECT_LT(mean(occ_nees_free), 1.5);  // 0.82
  EXPECT_GT(mean(occ_nees_snapped), 0.7);
  EXPECT_LT(mean(occ_nees_snapped), 1.5);  // 1.35
  EXPECT_LT(beyond99(int_dir_nees, 2), 0.35);      // 4.2 %
  // The lines' tail is their planes': where both planes' normals are within
  // their 99 % bound (82 % of the lines) the direction NEES is well inside
  // the 2-DoF bar (mean 0.63, median 0.37: the factor 2 on the
  // planes' covariance, plane_covariance_inflation, is conservative there);
  // the other 18 % have mean 12.7. Fixing the mean is the planes' job.
  EXPECT_GT(int_dir_nees_planes_ok.size(), 3 * int_dir_nees_planes_off.size());  // 290 vs 63
  EXPECT_LT(mean(int_dir_nees_planes_ok), 1.5 * 2);                            // 0.63
  // The bar, mean NEES within 0.7-1.5 times the degrees of freedom
  // (1.4-3 for 2 DoF), holds for both, with little margin: 2.78 for the
  // direction, 2.88 across the line (2.81 / 2.92 before the planes'
  // residual pass, 2.93 and 3.10 before far step parts,
  // planes.step_smooth_se_m). The wall + bookcase back segments of views 4
  // and 17 (2 cm apart at 3.6-4 m, one segment each) alone add 1.5 to the
  // direction's mean.
  EXPECT_GT(mean(int_dir_nees), 0.7 * 2);
  EXPECT_LT(mean(int_dir_nees), 1.5 * 2);  // 2.78
  EXPECT_GT(mean(int_end_nees), 0.7 * 2);
  EXPECT_LT(mean(int_end_nees), 1.5 * 2);  // 2.88
  EXPECT_GT(median(int_dir_nees_planes_ok), 1.39 / 6);                         // 0.36
}
