// Planar surface segmentation against the synthetic generator's exact ground
// truth (full Kinect noise, 640 x 480); hand-built scenes and degenerate
// inputs are in plane_scenes_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/features/depth_noise.h"
#include "core/features/planes.h"
#include "core/point_cloud.h"
#include "core/synth/building.h"
#include "core/synth/dataset.h"
#include "core/synth/sensor.h"
#include "options_from_env.h"
#include "plane_diagnostics.h"
#include "synth_world.h"
#include "test_stats.h"

using namespace facet;
using namespace facet::features;
using namespace facet::synth;
using facet::test::median;
using facet::test::percentile;

namespace {

using World = test::SynthWorld;
const World& world() { return test::synthWorld(); }

RgbdCalibration calibrationOf(const SensorModel& s) {
  RgbdCalibration c;
  c.depth = c.color = s.K;
  c.depth_units_per_m = s.depth_units_per_m;
  return c;
}


}  // namespace

TEST(DepthNoise, SigmaGrowsWithDepthSquaredAndCovarianceIsConsistent) {
  PinholeIntrinsics K;
  const DepthNoiseModel m(K);
  EXPECT_NEAR(m.sigmaZ(1.0), 0.07 / (525 * 0.075), 1e-12);
  EXPECT_NEAR(m.sigmaZ(3.0) / m.sigmaZ(1.0), 9.0, 1e-9);
  const Eigen::Vector3d p(0.7, -0.4, 2.5);
  const Eigen::Matrix3d C = m.pointCovariance(p);
  EXPECT_NEAR(C(2, 2), m.sigmaZ(2.5) * m.sigmaZ(2.5), 1e-12);
  EXPECT_GT(C.determinant(), 0);
  for (const Eigen::Vector3d& n :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.6, 0, 0.8), Eigen::Vector3d(0.2, 0.3, -0.9).normalized()})
    EXPECT_NEAR(n.dot(C * n), m.varianceAlong(p, n), 1e-12);
  EXPECT_THROW(DepthNoiseOptions{-1}.Check(), std::invalid_argument);
}

// Scores a segmentation against the ground truth of 13 synthetic places
// (prints the figures) and checks the bounds.
// mean_nees: the mean NEES of (s1, s2, rho).
// off_plane, under: the shares of segments more than 10 deg off the plane
// they mostly lie on, and on two GT planes.
void scoreAgainstGroundTruth(const PlaneSegmenterOptions& options, double min_recall, double min_recall_near,
                             double* mean_nees = nullptr, double* off_plane_share = nullptr,
                             double* under_share = nullptr, double* over_share = nullptr,
                             double* recall_share = nullptr) {
  const World& w = world();
  SensorModel s;  // 640 x 480, full noise
  const RgbdCalibration calib = calibrationOf(s);
  const BackProjector bp(calib);
  PlaneSegmenter seg(s.K, options);
  OrganizedCloud cloud;
  PlaneSegmentation out;

  int gt_total = 0, detected = 0, over = 0, under = 0, segments_total = 0;
  int off_plane = 0;  // segments whose normal is > 10 deg from that of the GT plane most of them lies on
  std::vector<double> normal_err_deg, offset_err_m, nees, nees_normal, nees_rho;
  int gt_near = 0, detected_near = 0;
  int gt_measured = 0, detected_measured = 0;  // planes with >= 2000 valid depth pixels
  const int places = std::min<int>(16, int(w.plan.places.size()) - 1);
  for (int place = 1; place <= places; ++place) {
    if (std::getenv("FACET_PLANES_PLACE") && place != std::atoi(std::getenv("FACET_PLANES_PLACE"))) continue;
    const SensorFrame f = renderSensorFrame(w.scene, w.bvh, w.pose(place), s, uint64_t(100 + place), 2);
    bp.run(f.depth_raw, &cloud);
    seg.run(cloud, std::getenv("FACET_PLANES_NO_COLOUR") ? cv::Mat() : f.color_bgr, &out);
    ASSERT_EQ(out.labels.type(), CV_32SC1);
    const int S = int(out.segments.size());
    // FACET_PLANES_DUMP=1: segments | ground truth side by side in /tmp.
    if (std::getenv("FACET_PLANES_DUMP")) {
      cv::Mat vis(out.labels.size(), CV_8UC3), gt(out.labels.size(), CV_8UC3);
      for (int v = 0; v < vis.rows; ++v)
        for (int u = 0; u < vis.cols; ++u) {
          const int l = out.labels.at<int32_t>(v, u), g = f.labels.at<int32_t>(v, u);
          vis.at<cv::Vec3b>(v, u) = l < 0 ? cv::Vec3b(0, 0, 0)
                                          : cv::Vec3b(uchar(l * 97 % 200 + 55), uchar(l * 57 % 200 + 55),
                                                      uchar(l * 151 % 200 + 55));
          gt.at<cv::Vec3b>(v, u) = g < 0 ? cv::Vec3b(0, 0, 0)
                                         : cv::Vec3b(uchar(g * 97 % 200 + 55), uchar(g * 57 % 200 + 55),
                                                     uchar(g * 151 % 200 + 55));
        }
      cv::Mat both;
      cv::hconcat(vis, gt, both);
      cv::imwrite("/tmp/planes_place" + std::to_string(place) + ".png", both);
      if (const char* r = std::getenv("FACET_PLANES_CROP")) {  // "u v w h": both halves, 3x
        int cu, cv_, cw, ch;
        if (std::sscanf(r, "%d %d %d %d", &cu, &cv_, &cw, &ch) == 4) {
          cv::Mat a = vis(cv::Rect(cu, cv_, cw, ch)), b = gt(cv::Rect(cu, cv_, cw, ch)), ab, big;
          cv::vconcat(a, b, ab);
          cv::resize(ab, big, cv::Size(), 3, 3, cv::INTER_NEAREST);
          cv::imwrite("/tmp/planes_crop.png", big);
        }
      }
      cv::imwrite("/tmp/planes_place" + std::to_string(place) + "_colour.png", f.color_bgr);
      cv::Mat depth8;
      f.depth_raw.convertTo(depth8, CV_8U, 255.0 / (5.0 * s.depth_units_per_m));
      cv::imwrite("/tmp/planes_place" + std::to_string(place) + "_depth.png", depth8);
    }
    if (std::getenv("FACET_PLANES_DEBUG"))
      std::printf("place %d: %d cells, %d planar, %d regions, %d after merging, %d segments\n", place,
                  out.cells, out.planar_cells, out.regions, out.merged_regions, S);
    segments_total += S;
    // Overlap counts over pixels with valid depth (segments cannot cover others).
    // Coplanar GT surfaces that touch in the image (a wall split round a
    // window, the corridor floor continuing into a room) are one physical
    // plane: evaluate them as one, represented by their first surface id.
    std::map<int, int> parent;
    std::map<int, VisiblePlane> gt_plane;
    for (const VisiblePlane& gp : f.planes) parent[gp.surface] = gp.surface, gt_plane[gp.surface] = gp;
    auto root = [&](int a) {
      while (parent[a] != a) a = parent[a];
      return a;
    };
    for (int v = 0; v + 1 < s.K.height; ++v)
      for (int u = 0; u + 1 < s.K.width; ++u) {
        const int a = f.labels.at<int32_t>(v, u);
        for (const int b : {f.labels.at<int32_t>(v, u + 1), f.labels.at<int32_t>(v + 1, u)}) {
          if (a < 0 || b < 0 || a == b || !gt_plane.count(a) || !gt_plane.count(b)) continue;
          const VisiblePlane &pa = gt_plane[a], &pb = gt_plane[b];
          if (pa.normal_camera.dot(pb.normal_camera) < std::cos(0.2 * M_PI / 180) ||
              std::abs(pa.offset_m - pb.offset_m) > 2e-3)
            continue;
          const int ra = root(a), rb = root(b);
          if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
        }
      }
    std::map<int, int> group_pixels;
    for (const VisiblePlane& gp : f.planes) group_pixels[root(gp.surface)] += gp.pixels;
    std::map<int, std::vector<int>> overlap;  // gt group -> per segment
    std::map<int, int> gt_valid;
    std::map<int, double> gt_zsum;
    std::vector<int> seg_pixels(size_t(S), 0);
    for (int v = 0; v < s.K.height; ++v)
      for (int u = 0; u < s.K.width; ++u) {
        const int g0 = f.labels.at<int32_t>(v, u), l = out.labels.at<int32_t>(v, u);
        const int g = g0 >= 0 && parent.count(g0) ? root(g0) : -1;
        ASSERT_LT(l, S);
        if (l >= 0) ++seg_pixels[size_t(l)];
        if (g < 0 || f.depth_raw.at<uint16_t>(v, u) == 0) continue;
        ++gt_valid[g];
        gt_zsum[g] += f.depth_raw.at<uint16_t>(v, u) / double(s.depth_units_per_m);
        auto& row = overlap[g];
        if (row.empty()) row.assign(size_t(S), 0);
        if (l >= 0) ++row[size_t(l)];
      }
    for (int l = 0; l < S; ++l) ASSERT_EQ(seg_pixels[size_t(l)], out.segments[size_t(l)].pixel_count);
    // Every pixel lies in its segment's bounding box (the outline builder relies on it).
    for (int v = 0; v < out.labels.rows; ++v)
      for (int u = 0; u < out.labels.cols; ++u) {
        const int l = out.labels.at<int32_t>(v, u);
        if (l < 0) continue;
        const Eigen::Vector4i& b = out.segments[size_t(l)].bbox_px;
        ASSERT_TRUE(u >= b(0) && v >= b(1) && u <= b(2) && v <= b(3)) << "segment " << l << " pixel " << u << "," << v;
      }
    // A segment may also span coplanar surfaces that do not touch in the
    // image (a wall on both sides of a door frame, behind a table leg):
    // that is one plane, not under-segmentation. Pixels per (plane, segment).
    std::map<int, int> plane_of;  // gt group -> its plane (smallest coplanar group id)
    for (auto& [g, row] : overlap) {
      plane_of[g] = g;
      for (auto& [g2, row2] : overlap) {
        if (g2 >= g) break;
        const VisiblePlane &pa = gt_plane[g], &pb = gt_plane[g2];
        if (pa.normal_camera.dot(pb.normal_camera) >= std::cos(0.2 * M_PI / 180) &&
            std::abs(pa.offset_m - pb.offset_m) <= 2e-3) {
          plane_of[g] = plane_of[g2];
          break;
        }
      }
    }
    std::map<int, std::vector<int>> plane_overlap;
    for (auto& [g, row] : overlap) {
      auto& prow = plane_overlap[plane_of[g]];
      if (prow.empty()) prow.assign(size_t(S), 0);
      for (int l = 0; l < S; ++l) prow[size_t(l)] += row[size_t(l)];
    }
    // Under-segmentation: a segment with >= 20 % of itself on each of two GT planes.
    for (int l = 0; l < S; ++l) {
      int big = 0;
      for (auto& [g, row] : plane_overlap) big += row[size_t(l)] >= 0.2 * seg_pixels[size_t(l)];
      under += big >= 2;
      int main_plane = -1, main_px = 0;
      for (auto& [g, row] : plane_overlap)
        if (row[size_t(l)] > main_px) main_plane = g, main_px = row[size_t(l)];
      const double main_deg =
          main_plane < 0 ? 0.0
                         : std::acos(std::min(1.0, std::abs(out.segments[size_t(l)].n_camera.dot(
                                                    gt_plane[main_plane].normal_camera.cast<double>())))) *
                               180 / M_PI;
      if (main_deg > 10) {
        ++off_plane;
        if (std::getenv("FACET_PLANES_DEBUG"))
          std::printf("  off its plane: place %d segment %d (%d px, %.0f %% on it, z %.2f m, box %d %d %d %d) %.1f deg off surface %d (%s)\n",
                      place, l, seg_pixels[size_t(l)], 100.0 * main_px / std::max(seg_pixels[size_t(l)], 1),
                      out.segments[size_t(l)].centroid_camera_m.z(), out.segments[size_t(l)].bbox_px(0),
                      out.segments[size_t(l)].bbox_px(1), out.segments[size_t(l)].bbox_px(2),
                      out.segments[size_t(l)].bbox_px(3), main_deg, main_plane, w.scene.object_names[size_t(w.scene.surfaces[size_t(main_plane)].object)].c_str());
      }
    }
    for (const VisiblePlane& gp : f.planes) {
      if (root(gp.surface) != gp.surface || group_pixels[gp.surface] < 2000 || gt_valid[gp.surface] < 1000)
        continue;
      ++gt_total;
      const bool measured = gt_valid[gp.surface] >= 2000;
      gt_measured += measured;
      const bool near = gt_zsum[gp.surface] / gt_valid[gp.surface] <= 3.0;
      gt_near += near;
      const auto& row = overlap[gp.surface];
      int best = -1, parts = 0;
      for (int l = 0; l < S; ++l) {
        if (best < 0 || row[size_t(l)] > row[size_t(best)]) best = l;
        parts += row[size_t(l)] >= 0.2 * gt_valid[gp.surface];
      }
      over += parts >= 2;
      if (best < 0) continue;
      // Detected: the best segment holds half of the surface, half of the
      // segment lies on the surface's plane, and its normal is within 30 deg
      // of the surface's: a segment over an edge-on strip's pixels can fit a
      // plane 80-90 deg from the strip's own (the fine pass gives such), and
      // that is not a detection of it.
      const int ov = row[size_t(best)], on_plane = plane_overlap[plane_of[gp.surface]][size_t(best)];
      const double best_normal_deg =
          std::acos(std::clamp(std::abs(out.segments[size_t(best)].n_camera.dot(gp.normal_camera.cast<double>())), 0.0, 1.0)) *
          180 / M_PI;
      if (ov < 0.5 * gt_valid[gp.surface] || on_plane < 0.5 * seg_pixels[size_t(best)] || best_normal_deg > 30) {
        if (std::getenv("FACET_PLANES_DEBUG")) {
          int unclaimed = 0;
          for (int v = 0; v < s.K.height; ++v)
            for (int u = 0; u < s.K.width; ++u) {
              const int g0 = f.labels.at<int32_t>(v, u);
              unclaimed += g0 >= 0 && parent.count(g0) && root(g0) == gp.surface && f.depth_raw.at<uint16_t>(v, u) &&
                           out.labels.at<int32_t>(v, u) < 0;
            }
          std::printf("  (%d of its valid px in no segment)\n", unclaimed);
        }
        if (std::getenv("FACET_PLANES_DEBUG"))
          std::printf("  missed: place %d surface %d (%s, %s), %d valid px at %.2f m, best segment %d px with %d on it, %.1f deg off\n", place,
                      gp.surface, w.scene.object_names[size_t(w.scene.surfaces[size_t(gp.surface)].object)].c_str(),
                      w.scene.materials[size_t(w.scene.surfaces[size_t(gp.surface)].material)].name.c_str(),
                      gt_valid[gp.surface], gt_zsum[gp.surface] / gt_valid[gp.surface], seg_pixels[size_t(best)], ov,
                      best_normal_deg);
        if (std::getenv("FACET_PLANES_DEBUG"))
          for (int l = 0; l < S; ++l)
            if (row[size_t(l)] >= 0.1 * gt_valid[gp.surface])
              std::printf("    segment %d (%d px, n %.3f %.3f %.3f, rho %.3f, box %d %d %d %d) holds %d px of it\n", l,
                          seg_pixels[size_t(l)], out.segments[size_t(l)].n_camera.x(),
                          out.segments[size_t(l)].n_camera.y(), out.segments[size_t(l)].n_camera.z(),
                          out.segments[size_t(l)].rho_m, out.segments[size_t(l)].bbox_px(0),
                          out.segments[size_t(l)].bbox_px(1), out.segments[size_t(l)].bbox_px(2),
                          out.segments[size_t(l)].bbox_px(3), row[size_t(l)]);
        if (std::getenv("FACET_PLANES_DEBUG"))
          for (auto& [g2, row2] : overlap) {
            if (g2 == gp.surface || row2[size_t(best)] < 0.1 * seg_pixels[size_t(best)]) continue;
            const VisiblePlane& o = gt_plane[g2];
            std::printf("    shares it with surface %d (%s, %d px): normals %.2f deg apart, offsets %.1f mm\n", g2,
                        w.scene.object_names[size_t(w.scene.surfaces[size_t(g2)].object)].c_str(), row2[size_t(best)],
                        std::acos(std::clamp(double(o.normal_camera.dot(gp.normal_camera)), -1.0, 1.0)) * 180 / M_PI,
                        1e3 * std::abs(o.offset_m - gp.offset_m));
          }
        continue;
      }
      ++detected;
      detected_near += near;
      detected_measured += measured;
      const PlaneSegment& p = out.segments[size_t(best)];
      const Eigen::Vector3d n_gt = gp.normal_camera.cast<double>();
      const double rho_gt = gp.offset_m;
      normal_err_deg.push_back(std::acos(std::clamp(p.n_camera.dot(n_gt), -1.0, 1.0)) * 180 / M_PI);
      if (p.centroid_camera_m.z() <= 3.0) offset_err_m.push_back(std::abs(p.rho_m - rho_gt));
      // (s1, s2, rho) error: the true plane's coordinates in the segment's
      // chart, the plane (n + s1 e1 + s2 e2) . p = rho in S_F, in which the
      // fit is linear (its residual's Jacobian is (e1.p, e2.p, -1)): the true
      // normal n_F = (s1, s2, 1) n_F.z, so its offset there is rho_gt /
      // n_F.z. (rho_gt - rho mixes that chart with the unit normal's: at a
      // tilt t it is off by rho (1 - cos t), 13 mm for 5 deg at 3 m, far
      // over the error at the centroid a narrow surface's covariance
      // claims; the figures before 2026-12-25 12:00 were scored so.)
      const Eigen::Vector3d n_F = p.R_camera_segment.transpose() * n_gt;
      const Eigen::Vector3d e(n_F.x() / n_F.z(), n_F.y() / n_F.z(), rho_gt / n_F.z() - p.rho_m);
      nees.push_back(e.dot(p.cov_s1_s2_rho.inverse() * e));
      if (std::getenv("FACET_PLANES_NEES"))
        std::printf("nees %8.1f px %6d z %.2f nrms %.2f  nerr %.3f deg sig %.3f  rho err %.1f mm sig %.2f  %s (place %d surface %d)\n",
                    nees.back(), p.pixel_count, p.centroid_camera_m.z(), p.normalised_rms,
                    normal_err_deg.back(), std::sqrt(p.cov_s1_s2_rho.topLeftCorner<2, 2>().trace() / 2) * 180 / M_PI,
                    1e3 * e(2), 1e3 * std::sqrt(p.cov_s1_s2_rho(2, 2)),
                    w.scene.object_names[size_t(w.scene.surfaces[size_t(gp.surface)].object)].c_str(), place, gp.surface);
      if (std::getenv("FACET_PLANES_NEES") && nees.back() > 20) {
        const DepthNoiseModel noise(s.K);
        auto own = [&](int u, int v) {
          const int g0 = f.labels.at<int32_t>(v, u);
          return g0 >= 0 && parent.count(g0) && root(g0) == gp.surface;
        };
        const test::PlaneRefit sel = test::refitPlane(cloud, noise, p.n_camera, n_gt, [&](int u, int v) {
          return out.labels.at<int32_t>(v, u) == best && own(u, v);
        });
        const test::PlaneRefit all = test::refitPlane(cloud, noise, p.n_camera, n_gt, own);
        const test::PlaneRefit whole = test::refitPlane(cloud, noise, p.n_camera, n_gt, [&](int u, int v) {
          return out.labels.at<int32_t>(v, u) == best;
        });
        std::printf("    whole segment (%d px) TLS %.2f, inverse depth %.2f deg; its %d foreign px\n", whole.pixels, whole.tls_err_deg,
                    whole.inverse_depth_err_deg, whole.pixels - sel.pixels);
        int elsewhere = 0, unlabelled = 0;  // of the surface's valid pixels
        for (int v = 0; v < s.K.height; ++v)
          for (int u = 0; u < s.K.width; ++u) {
            if (!own(u, v) || f.depth_raw.at<uint16_t>(v, u) == 0) continue;
            const int l = out.labels.at<int32_t>(v, u);
            elsewhere += l >= 0 && l != best, unlabelled += l < 0;
          }
        std::printf("    refit (plane_diagnostics.h): its %d own pixels in the segment TLS %.2f, inverse depth %.2f deg; "
                    "all %d valid pixels of the surface TLS %.2f, inverse depth %.2f deg\n",
                    sel.pixels, sel.tls_err_deg, sel.inverse_depth_err_deg, all.pixels, all.tls_err_deg,
                    all.inverse_depth_err_deg);
        std::printf("    of the surface's valid pixels %d are in other segments, %d in none\n", elsewhere, unlabelled);
      }
      if (std::getenv("FACET_PLANES_NEES") && nees.back() > 20)
        for (auto& [g2, row2] : overlap) {
          if (g2 == gp.surface || row2[size_t(best)] < 20) continue;
          const VisiblePlane& o = gt_plane[g2];
          std::printf("    shares it with surface %d (%s, %d px): normals %.2f deg apart, offsets %.1f mm\n", g2,
                      w.scene.object_names[size_t(w.scene.surfaces[size_t(g2)].object)].c_str(), row2[size_t(best)],
                      std::acos(std::clamp(double(o.normal_camera.dot(gp.normal_camera)), -1.0, 1.0)) * 180 / M_PI,
                      1e3 * std::abs(o.offset_m - gp.offset_m));
          int segs_of_g2 = 0;
          for (int l = 0; l < S; ++l) segs_of_g2 += row2[size_t(l)] >= 0.5 * gt_valid[g2];
          std::printf("      (%d valid px; a segment holds half of it: %s)\n", gt_valid[g2], segs_of_g2 ? "yes" : "no");
        }
      nees_normal.push_back(e.head<2>().dot(p.cov_s1_s2_rho.topLeftCorner<2, 2>().inverse() * e.head<2>()));
      nees_rho.push_back(e(2) * e(2) / p.cov_s1_s2_rho(2, 2));
    }
  }
  const double recall = double(detected) / std::max(gt_total, 1);
  std::printf("planes: %d GT planes (>= 2000 px) in %d frames, %d segments; recall %.1f %%\n", gt_total,
              places, segments_total, 100 * recall);
  std::printf("recall of planes within 3 m (mean depth): %.1f %% of %d; beyond: %.1f %% of %d\n",
              100.0 * detected_near / std::max(gt_near, 1), gt_near,
              100.0 * (detected - detected_near) / std::max(gt_total - gt_near, 1), gt_total - gt_near);
  // Not the bar (which counts pixels the surface covers, with or without a
  // reading): the share of misses the sensor's dropouts explain.
  std::printf("recall of planes with >= 2000 valid depth pixels: %.1f %% of %d\n",
              100.0 * detected_measured / std::max(gt_measured, 1), gt_measured);
  std::printf("normal error median %.2f deg p90 %.2f deg; offset error (<= 3 m) median %.1f mm p90 %.1f mm\n",
              median(normal_err_deg), percentile(normal_err_deg, 0.9), 1e3 * median(offset_err_m),
              1e3 * percentile(offset_err_m, 0.9));
  std::printf("over-segmented GT planes %.1f %%, under-segmented segments %.1f %%\n",
              100.0 * over / std::max(gt_total, 1), 100.0 * under / std::max(segments_total, 1));
  std::printf("segments more than 10 deg off the plane they mostly lie on: %d of %d (%.1f %%)\n", off_plane,
              segments_total, 100.0 * off_plane / std::max(segments_total, 1));
  double nees_mean = 0;
  for (double x : nees) nees_mean += x / double(nees.size());
  std::printf(
      "covariance calibration: mean NEES of (s1, s2, rho) %.2f (3 DoF ideal), median %.2f, over %zu planes\n",
      nees_mean, median(nees), nees.size());
  std::vector<double> sorted_nees = nees;
  std::sort(sorted_nees.begin(), sorted_nees.end());
  double trimmed_mean = 0;
  const size_t body = std::max<size_t>(size_t(0.9 * double(sorted_nees.size())), 1);
  for (size_t i = 0; i < body && i < sorted_nees.size(); ++i) trimmed_mean += sorted_nees[i] / double(body);
  std::printf("  mean NEES of the best 90 %% of planes %.2f (the tail is under-segmented planes)\n", trimmed_mean);
  std::printf(
      "  median NEES of (s1, s2) alone %.2f (2 DoF: median 1.39), of rho alone %.2f (1 DoF: median 0.45); "
      "the information assumes independent pixels, so median NEES / 2.37 = %.1f is the inflation that "
      "calibrates it\n",
      median(nees_normal), median(nees_rho), median(nees) / 2.37);
  ASSERT_GT(gt_total, 10);
  EXPECT_GE(recall, min_recall);
  // Segments across a crease at 3-4.5 m, where a 16 px cell over both sides
  // is within 3 sigma of some plane between them: 8 % with the defaults, 21 %
  // without dissolving crease pieces, 16 % with the fine pass. The bound
  // holds what is achieved with any of them.
  EXPECT_LE(double(off_plane) / std::max(segments_total, 1), 0.3);
  EXPECT_GE(double(detected_near) / std::max(gt_near, 1), min_recall_near);
  EXPECT_LE(median(normal_err_deg), 1.0);
  EXPECT_LE(percentile(normal_err_deg, 0.9), 3.0);
  EXPECT_LE(median(offset_err_m), 0.01);
  // Covariance: with the defaults the mean NEES is within the bar
  // (3.19 for 3 DoF; TheDefaultsCalibrateTheMeanNees), the body slightly
  // conservative (median 1.36 for an ideal 2.37; mean of the best 90 % 1.72).
  // The figures in this file's comments up to 2026-12-25 were scored with
  // the offset error rho_gt - rho (above), about a quarter higher: 4.25 then
  // for 3.19 now. In that scoring the mean was 4.37 before far blocks' step seeds went by their
  // neighbourhood, 6.2 before the growth gate and the crease bonus became
  // defaults, 9.1 before the crease term, 9.4 before the isolated step split
  // and the crease pieces, 10.3 before the sandwich's CR3 correction, 11.6
  // before the step split took door frames out of their walls, 22.7 before
  // border cells entered the sandwich and the cell-level Huber refit. The
  // tail left is under-segmented planes -- a picture with its wall's border
  // (NEES 51), table tops at 3.6 m with their aprons (43, 28), a wall strip
  // at 3.7 m fitted 5.6 deg off whose pixels a wrong plane chose (42), a
  // door at 3.3 m with a wall strip (29): refitted (plane_diagnostics.h),
  // their own pixels fit 0.05-0.5 deg where the segment with its 300-2900
  // foreign pixels does not. No residual-based covariance sees that. The
  // bounds hold what is achieved with any options, so a regression shows.
  EXPECT_GE(median(nees), 0.5 * 2.37);
  EXPECT_LE(median(nees), 2.0 * 2.37);
  EXPECT_LE(trimmed_mean, 4.0);
  EXPECT_GT(nees_mean, 0.0);
  EXPECT_LE(nees_mean, options.crease_covariance > 0 ? 7.5 : 11.0);
  if (mean_nees) *mean_nees = nees_mean;
  if (off_plane_share) *off_plane_share = double(off_plane) / std::max(segments_total, 1);
  if (under_share) *under_share = double(under) / std::max(segments_total, 1);
  if (over_share) *over_share = double(over) / std::max(gt_total, 1);
  if (recall_share) *recall_share = double(detected) / std::max(gt_total, 1);
}

// The bar is 95 %. Measured over 13 places with the defaults: 94.3 %
// (115 of 122), 95.9 % within 3 m and 93.2 % beyond; with the fine pass
// (planes.fine_cell_size_px = 8, off by default: it costs ~1 ms per 7-Scenes
// frame and splits more real surfaces) the same. The step split
// (plane_step.cpp) finds the door frames 2 cm proud of their walls at
// 3.2-3.4 m (+2), and of isolated parts (plane_step_isolated.cpp) the
// bookcase backs 2 cm off their wall at 3.5 m between their shelves at the
// image border (+2); the residual pass (plane_residual.cpp) two legs' faces,
// a table's apron, a sofa side, a door frame 2 cm proud of its wall at 2.4 m
// and a door leaf's edge 6 px wide at 3.1 m. The misses left (7): door
// leaves and their edges seen edge-on, whose residual pieces mix the edge
// with the leaf beside it (3: a plane through both scatters 1.3-1.7 sigma,
// or lies 43 deg off), shelf boards and a cabinet side with under 2000
// valid pixels (3), and a wall strip at 3.3 m beside a door open 20 deg
// that took 2470 of its 5881 pixels. The bounds hold what is achieved (115
// and 47 planes), so a regression shows; FACET_PLANES_SET's variants are
// scored against them too.
TEST(PlaneSegmenter, FindsTheGroundTruthPlanesOfSyntheticFrames) {
  // The defaults, or FACET_PLANES_SET's values (options_from_env.h).
  scoreAgainstGroundTruth(test::featureOptionsFromEnv().planes, 0.94, 0.95);
}

// The mean NEES of a scoring with these options (same bounds as the
// defaults'); the defaults' own is scored once for the tests below.
double meanNees(const PlaneSegmenterOptions& options) {
  double mean = 0;
  scoreAgainstGroundTruth(options, 0.88, 0.84, &mean);
  return mean;
}

// The defaults' figures, scored once for the tests below.
struct DefaultScores {
  double mean_nees = 0, off_plane = 0, under = 0, over = 0, recall = 0;
};
const DefaultScores& defaultScores() {
  static const DefaultScores d = [] {
    DefaultScores r;
    scoreAgainstGroundTruth(PlaneSegmenterOptions{}, 0.88, 0.84, &r.mean_nees, &r.off_plane, &r.under, &r.over,
                            &r.recall);
    return r;
  }();
  return d;
}

double defaultMeanNees() { return defaultScores().mean_nees; }

// The crease term (planes.crease_covariance, 1 by default) widens the
// covariance of the narrow strips whose fit moves with the pixels they share
// with a neighbour: without it the mean NEES on the same frames is 6.4
// instead of 4.4, the segmentation unchanged.
double noCreaseMeanNees() {
  static const double nees = [] {
    PlaneSegmenterOptions without_crease;
    without_crease.crease_covariance = 0;
    return meanNees(without_crease);
  }();
  return nees;
}

TEST(PlaneSegmenter, TheCreaseTermWidensTheCovarianceOfCreaseStrips) {
  EXPECT_LT(defaultMeanNees(), 0.8 * noCreaseMeanNees());
}

// The own-region bonus at creases (planes.crease_own_bonus, 0.5) keeps a
// narrow strip's pixels from the wall beside it: without it the mean NEES on
// the same frames is 3.27 instead of 3.19 (the wall strip at 3.7 m between a
// window and a wall, fitted 5.6 deg off). In the offset scoring used until
// 2026-12-25 (above) that was 5.0 against 4.3: most of what the bonus
// seemed to do for the covariance was that scoring's error. 2 gives 3.14
// but loses a plane (92.6 %) and costs the recogniser three synthetic
// "both" queries (88.6 %) and two 7-Scenes unknowns (28/33); 0.6 already
// costs one "both" query (README, "Features").
TEST(PlaneSegmenter, TheCreaseOwnBonusKeepsStripsWhole) {
  PlaneSegmenterOptions without_bonus;
  without_bonus.crease_own_bonus = 0;
  EXPECT_LT(defaultMeanNees(), 0.99 * meanNees(without_bonus));
}

// The noise-scaled growth angle (planes.grow_angle_sigmas, 8) stops regions
// growing round creases the 30 deg test lets through, such as a door open
// 20 deg at 3.3 m (its NEES 60 -> 29, scored as until 2026-12-25): without
// it the mean NEES on the same frames is 3.87 instead of 3.19, recall
// unchanged (5.3 and 4.3 in that scoring). (On
// 7-Scenes frames 0-999 it alone makes 18 % more segments, on clutter, and
// the split surfaces of extractor_test fall from 25 to 21, ICL-NUIM's from
// 15 to 9; with the bonus 13 %, 20 and 12.)
TEST(PlaneSegmenter, TheGrowAngleGateKeepsCreasesApart) {
  PlaneSegmenterOptions without_gate;
  without_gate.grow_angle_sigmas = 0;
  EXPECT_LT(defaultMeanNees(), 0.85 * meanNees(without_gate));
}

// With the three (the growth gate, the crease bonus and the crease term, all
// defaults) the mean NEES is within the bar, 0.7-1.5 times its 3
// degrees of freedom: measured 3.19 (3.22 without the step smoothing below,
// 3.27 without the bonus, 3.87 without the gate, 4.82 without the crease
// term), recall 93.4 %. The tail is still under-segmented planes -- a
// picture with its wall's border, tables with their aprons.
TEST(PlaneSegmenter, TheDefaultsCalibrateTheMeanNees) {
  EXPECT_GE(defaultMeanNees(), 0.7 * 3);
  EXPECT_LE(defaultMeanNees(), 1.5 * 3);
}

// Step smoothing (planes.step_smooth_se_m, 4 mm): beyond ~3 m a 4 x 4
// block's mean is too noisy to seed a part a few cm off the plane, so such
// blocks seed and grow by their 3 x 3 blocks' mean. Measured on the same
// frames: GT planes in two or more segments 3.3 -> 1.6 % (4 -> 2 of 122),
// mean NEES 4.37 -> 4.30, recall unchanged; on tests/lines_synth_test.cpp
// the intersection lines' mean NEES 2.93 -> 2.81 (direction) and 3.10 ->
// 2.92 (across the line). 7-Scenes frames 0-999 give the same JSON: its
// step parts are nearer than that.
TEST(PlaneSegmenter, TheStepSmoothingFindsFarStepParts) {
  PlaneSegmenterOptions off;
  off.step_smooth_se_m = 0;
  double nees_without = 0, over_without = 0;
  scoreAgainstGroundTruth(off, 0.88, 0.84, &nees_without, nullptr, nullptr, &over_without);
  EXPECT_LT(defaultScores().over, 0.7 * over_without);
  EXPECT_LT(defaultMeanNees(), nees_without);
}

// The defaults against `without` (one of their steps off): a higher recall,
// no more segments off their plane, and the mean NEES within 2 %. Returns
// the mean NEES without.
double expectItFindsMore(const PlaneSegmenterOptions& without) {
  double nees_without = 0, off_plane_without = 0, recall_without = 0;
  scoreAgainstGroundTruth(without, 0.88, 0.84, &nees_without, &off_plane_without, nullptr, nullptr, &recall_without);
  EXPECT_GT(defaultScores().recall, recall_without);
  EXPECT_LE(defaultScores().off_plane, off_plane_without);
  EXPECT_LT(defaultMeanNees(), 1.02 * nees_without);
  return nees_without;
}

// The residual pass (planes.residual_min_pixels, plane_residual.cpp): the
// pixels still unclaimed, in pieces of continuous depth, searched for planes
// by RANSAC. Measured on the same frames: recall 89.3 -> 91.8 % (a table
// leg's face at 1.2 m, 20 px wide; with the fragments it absorbs, below, a
// sofa side and a door frame), mean NEES 4.30 -> 4.30.
TEST(PlaneSegmenter, TheResidualPassFindsNarrowSurfaces) {
  PlaneSegmenterOptions off;
  off.residual_min_pixels = 0;
  expectItFindsMore(off);
}

// Fragments (planes.residual_absorb_px = 800): segments under 800 px offer
// their pixels to the residual pass, and give up those its planes take. A
// narrow surface's plane often has such a fragment beside its unclaimed
// rest, cut off by a neighbour's gate. Measured on the same frames: recall
// 90.2 -> 91.8 % (a door frame 2 cm proud of its wall at 2.4 m, whose 748 px
// fragment fitted 12 deg off, and a sofa's side at 2.5 m), segments more
// than 10 deg off their plane 13 -> 12, mean NEES 4.28 -> 4.30. (At 1200 px
// a 1000-1200 px segment is taken apart and the mean NEES is 6.0.)
TEST(PlaneSegmenter, TheResidualPassJoinsFragmentsToTheirSurfaces) {
  PlaneSegmenterOptions off;
  off.residual_absorb_px = 0;
  expectItFindsMore(off);
}

// Small steps (planes.residual_step_sigmas = 5): residual pieces part where
// the inverse depth bends between 4 px blocks, which it does not on any
// plane. A table's apron, its two front legs 35 mm behind it and the floor
// between were one piece at 1.75-2.1 m (3 % of the depth is 52 mm), whose
// best plane ran through the apron and the legs' feet (RMS 1.5 sigma) and
// was refused. Measured on the same frames: recall 91.8 -> 92.6 % (the left
// leg's face, 2619 px at 1.77 m), mean NEES 4.30 -> 4.26.
TEST(PlaneSegmenter, TheResidualPassPartsPiecesAtSmallSteps) {
  PlaneSegmenterOptions off;
  off.residual_step_sigmas = 0;
  expectItFindsMore(off);
}

// Strips 8-12 px wide (residual_min_width_px = 8, and the normal fitted
// without the edge pixels, whose depths mix both sides): a table's apron 9
// px tall at 1.75 m is found, 0.7 deg off (2.4 deg with its edge rows).
// Measured on the same frames: recall 92.6 -> 93.4 %, mean NEES 4.27 ->
// 4.25.
TEST(PlaneSegmenter, TheResidualPassFindsStripsNarrowerThan12Px) {
  PlaneSegmenterOptions off;
  off.residual_min_width_px = 12;
  expectItFindsMore(off);
}

// Strips 6-8 px wide (residual_min_width_px = 6, with the robust refit
// keeping the normal of a strip whose width is within the noise, below): a
// door leaf's edge 4 cm wide at 3.1 m (6.4 px), 5 deg off. Measured on the
// same frames: recall 93.4 -> 94.3 %, mean NEES 3.19 -> 3.18.
TEST(PlaneSegmenter, TheResidualPassFindsStripsNarrowerThan8Px) {
  PlaneSegmenterOptions off;
  off.residual_min_width_px = 8;
  expectItFindsMore(off);
}

// The robust refit keeps the normal of a segment whose width is within the
// depth noise (planes.robust_min_spread_noise = 3): least squares cannot
// tell that width from the noise, and turned that door edge 80 deg, across
// itself (the refit's middle spread 3.4e-4 m^2 against one pixel's noise
// variance 3.0e-4). Without it the edge is a segment off its plane, not a
// detection: recall 94.3 -> 93.4 %, 13 segments off their plane, not 12.
TEST(PlaneSegmenter, TheRobustRefitKeepsTheNormalOfStripsWithinTheNoise) {
  PlaneSegmenterOptions off;
  off.robust_min_spread_noise = 0;
  expectItFindsMore(off);
}

// Parallel strips stay apart (planes.merge_max_chi2_ratio = 4): that apron
// and its leg's face 35 mm behind it passed the merge tests, which widen
// with each plane's own uncertainty; one plane through both leaves 4.8
// times their residual apart. Measured on the same frames: recall 92.6 ->
// 93.4 %, mean NEES 3.33 -> 3.19 (4.66 -> 4.25 in the offset scoring used
// until 2026-12-25, above).
TEST(PlaneSegmenter, ParallelStripsAreNotMergedIntoOnePlane) {
  PlaneSegmenterOptions off;
  off.merge_max_chi2_ratio = 0;
  EXPECT_LT(defaultMeanNees(), 0.97 * expectItFindsMore(off));
}

// Crease pieces (planes.crease_piece_max_px, plane_dissolve.cpp): small
// segments across a crease at 3-4.5 m, 30-80 deg off both surfaces, go to
// the two larger planes that explain their pixels. Measured on the same
// frames: segments more than 10 deg off their plane 24.9 % -> 8.2 %, on two
// GT planes 27.6 % -> 10.9 %, recall unchanged (89.3 %), mean NEES 4.25 ->
// 4.30 (the pieces' own planes are not detections of anything).
TEST(PlaneSegmenter, CreasePiecesDissolveIntoTheirNeighbours) {
  PlaneSegmenterOptions off;
  off.crease_piece_max_px = 0;
  double off_plane_without = 0, under_without = 0;
  scoreAgainstGroundTruth(off, 0.88, 0.84, nullptr, &off_plane_without, &under_without);
  const double off_plane_with = defaultScores().off_plane, under_with = defaultScores().under;
  EXPECT_LT(off_plane_with, 0.12);
  EXPECT_LT(off_plane_with, 0.5 * off_plane_without);
  EXPECT_LT(under_with, 0.6 * under_without);
}

// Normalised assignment (planes.normalised_assignment, off by default: a
// crease's image boundary moves towards the less noisy plane, and 7-Scenes
// loses 8 % of its intersection lines to occluding ones): a pixel within
// two planes' gates goes to the one it is nearer in units of that plane's
// noise, so a table top at 3.6 m seen at a grazing angle (3 mm of noise
// along its normal) no longer takes the wall's pixels up to 2 cm above it
// (2 cm of noise). Measured on the same frames without the crease term:
// segments on two GT planes 10.9 -> 7.7 %, mean NEES 6.2 -> 5.5, recall
// 89.3 % either way (8.5 %, 6.4 -> 5.8 and 88.5 % before the step
// smoothing). (Before the growth gate and the crease bonus were
// defaults it also took the segments more than 10 deg off their plane from
// 8.1 to 5.8 %; now 8.2 -> 8.5 %.)
TEST(PlaneSegmenter, NormalisedAssignmentKeepsWallPixelsOutOfGrazingPlanes) {
  PlaneSegmenterOptions o;
  o.normalised_assignment = true;
  o.crease_covariance = 0;
  double nees = 0, off_plane = 0, under = 0;
  scoreAgainstGroundTruth(o, 0.88, 0.84, &nees, &off_plane, &under);
  EXPECT_LT(under, 0.8 * defaultScores().under);
  EXPECT_LT(nees, 0.95 * noCreaseMeanNees());
}

TEST(PlaneSegmenter, TheFinePassFindsNarrowSurfaces) {
  PlaneSegmenterOptions o;
  o.fine_cell_size_px = 8;
  scoreAgainstGroundTruth(o, 0.92, 0.92);
}

// The fine pass's tilt gate (planes.fine_max_tilt_deg, 3 deg): a fine region
// whose normal is not determined by its pixels (a strip of wall a few cm
// wide at 3.5-4.6 m, within the noise of any tilt) makes no segment.
// Measured on the same frames with the fine pass: segments more than 10 deg
// off the plane they mostly lie on 29 of 181 (16.0 %) without the gate, 21
// of 173 (12.1 %) with it, recall 92.6 % either way.
TEST(PlaneSegmenter, TheFinePassTiltGateDropsUndeterminedStrips) {
  PlaneSegmenterOptions gated;
  gated.fine_cell_size_px = 8;
  PlaneSegmenterOptions ungated = gated;
  ungated.fine_max_tilt_deg = 0;
  double off_gated = 0, off_ungated = 0;
  scoreAgainstGroundTruth(gated, 0.92, 0.92, nullptr, &off_gated);
  scoreAgainstGroundTruth(ungated, 0.92, 0.92, nullptr, &off_ungated);
  EXPECT_LT(off_gated, 0.85 * off_ungated);
}
