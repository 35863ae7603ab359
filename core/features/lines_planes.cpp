// LineExtractor, the parts that use the plane segments (see lines.h): lines
// on a plane (snapped occluding edges, colour edges), plane-plane
// intersections, and the covariance propagation shared by every kind.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include "core/features/simd_clones.h"

#include "core/features/lines.h"

namespace facet::features {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

// At most 8 parameters per line: fixed-capacity Eigen types, no heap.
using Params = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>;
using ParamCov = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;
using Ends = Eigen::Matrix<double, 6, 1>;  // p0, p1

// The normal perturbed in the segment frame as in PlaneSegment:
// n' ~ R (s1, s2, 1), normalised.
Eigen::Vector3d perturbedNormal(const PlaneSegment& p, double s1, double s2) {
  return (p.R_camera_segment * Eigen::Vector3d(s1, s2, 1)).normalized();
}

// Endpoints f(x) and their first-order covariance J cov J^T by central
// differences (steps of 1e-3 sigma per parameter, so the linearisation is
// the one the covariance describes). The direction's covariance follows from
// the same evaluations, expressed in directionTangentBasis(). Returns false
// when f is undefined anywhere it is evaluated.
template <class F>
bool propagate(const F& f, const Params& x0, const ParamCov& cov, LineSegment3D* line) {
  Ends e0;
  if (!f(x0, &e0)) return false;
  const int P = int(x0.size());
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 8> J(6, P);
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 8> Jd(3, P);
  for (int k = 0; k < P; ++k) {
    const double sigma = std::sqrt(std::max(cov(k, k), 0.0));
    if (!(sigma > 0)) {
      J.col(k).setZero(), Jd.col(k).setZero();
      continue;
    }
    const double h = 1e-3 * sigma;
    Params xp = x0, xm = x0;
    xp(k) += h, xm(k) -= h;
    Ends ep, em;
    if (!f(xp, &ep) || !f(xm, &em)) return false;
    J.col(k) = (ep - em) / (2 * h);
    const Eigen::Vector3d dp = (ep.tail<3>() - ep.head<3>()).normalized();
    const Eigen::Vector3d dm = (em.tail<3>() - em.head<3>()).normalized();
    Jd.col(k) = (dp - dm) / (2 * h);
  }
  line->p0_camera_m = e0.head<3>();
  line->p1_camera_m = e0.tail<3>();
  const Eigen::Vector3d d = line->p1_camera_m - line->p0_camera_m;
  line->length_m = d.norm();
  if (!(line->length_m > 0)) return false;
  line->direction_camera = d / line->length_m;
  const Eigen::Matrix<double, 6, 6> C = J * cov * J.transpose();
  line->cov_p0_m2 = 0.5 * (C.topLeftCorner<3, 3>() + C.topLeftCorner<3, 3>().transpose());
  line->cov_p1_m2 = 0.5 * (C.bottomRightCorner<3, 3>() + C.bottomRightCorner<3, 3>().transpose());
  const Eigen::Matrix<double, 3, 2> B = directionTangentBasis(*line);
  const Eigen::Matrix2d Cd = B.transpose() * (Jd * cov * Jd.transpose()) * B;
  line->cov_direction_rad2 = 0.5 * (Cd + Cd.transpose());
  return line->cov_p0_m2.allFinite() && line->cov_p1_m2.allFinite() && line->cov_direction_rad2.allFinite();
}

}  // namespace

// Shared by both image-line models: x = (lateral offset, angle, depth
// parameters..., s0, s1); the 2-D line is c + delta n + s t rotated by the
// angle, and depthAt(x, s, ray) gives the 3-D point on a pixel ray.
template <class DepthAt>
bool LineExtractor::finishImageLine(const Eigen::Vector2d& c, const Eigen::Vector2d& t, const ImageFit& fit,
                                    Params x0, ParamCov cov, const DepthAt& depthAt,
                                    LineSegment3D* line) const {
  const int P = int(x0.size());
  const double N = double(pts_.size());
  // Lateral offset at the centroid (px^2): the fit's and the shared part.
  cov(0, 0) = fit.sigma_l * fit.sigma_l / N + fit.sigma_systematic_px * fit.sigma_systematic_px;
  cov(1, 1) = fit.sigma_l * fit.sigma_l / fit.sum_s2;  // angle (rad^2), uncorrelated with it
  const double se2 = opt_.endpoint_sigma_px * opt_.endpoint_sigma_px;
  x0(P - 2) = fit.s_min, x0(P - 1) = fit.s_max;
  cov(P - 2, P - 2) = se2, cov(P - 1, P - 1) = se2;
  auto pixelAt = [&c, &t](const Params& x, double s) {
    const double ct = std::cos(x(1)), st = std::sin(x(1));
    const Eigen::Vector2d tt(ct * t.x() - st * t.y(), st * t.x() + ct * t.y());
    return Eigen::Vector2d(c + x(0) * Eigen::Vector2d(-tt.y(), tt.x()) + s * tt);
  };
  auto f = [&](const Params& x, Ends* e) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d px = pixelAt(x, x(P - 2 + k));
      Eigen::Vector3d p;
      if (!depthAt(x, x(P - 2 + k), ray(px.x(), px.y()), &p)) return false;
      e->segment<3>(3 * k) = p;
    }
    return true;
  };
  if (!propagate(f, x0, cov, line)) return false;
  if (line->length_m < opt_.min_length_m) return false;
  const Eigen::Vector2d e0 = pixelAt(x0, fit.s_min), e1 = pixelAt(x0, fit.s_max);
  line->p0_px = e0.template cast<float>();
  line->p1_px = e1.template cast<float>();
  return true;
}

bool LineExtractor::finishInverseDepth(const Eigen::Vector2d& c, const Eigen::Vector2d& t,
                                       const ImageFit& fit, double a, double b, const Eigen::Matrix2d& cov_ab,
                                       LineSegment3D* line) const {
  Params x0 = Params::Zero(6);
  ParamCov cov = ParamCov::Zero(6, 6);
  x0(2) = a, x0(3) = b;
  cov.block<2, 2>(2, 2) = cov_ab;
  // Depths of a line of 30 m and more are not measurements.
  auto depthAt = [](const Params& x, double s, const Eigen::Vector3d& r, Eigen::Vector3d* p) {
    const double w = x(2) + x(3) * s;
    if (!(w > 1.0 / 30)) return false;
    *p = r / w;
    return true;
  };
  return finishImageLine(c, t, fit, x0, cov, depthAt, line);
}

bool LineExtractor::finishOnPlane(const Eigen::Vector2d& c, const Eigen::Vector2d& t, const ImageFit& fit,
                                  const PlaneSegment& plane, LineSegment3D* line) const {
  Params x0 = Params::Zero(7);
  ParamCov cov = ParamCov::Zero(7, 7);
  cov.block<3, 3>(2, 2) = plane.cov_s1_s2_rho * opt_.plane_covariance_inflation;
  // Ray-plane intersection. At grazing incidence a tenth of a degree of
  // normal error moves the point by centimetres along the ray, so rays
  // meeting the plane more obliquely than snap_max_incidence_deg are refused
  // (the caller falls back to the edge pixels' own depths).
  const double min_cos = std::cos(opt_.snap_max_incidence_deg * kDegToRad);
  auto depthAt = [&plane, min_cos](const Params& x, double, const Eigen::Vector3d& r, Eigen::Vector3d* p) {
    const Eigen::Vector3d n = perturbedNormal(plane, x(2), x(3));
    const double rho = plane.rho_m + x(4), nr = n.dot(r);
    if (!(nr < -min_cos * r.norm()) || !(rho < 0)) return false;
    *p = r * (rho / nr);
    return p->z() < 30;
  };
  return finishImageLine(c, t, fit, x0, cov, depthAt, line);
}

// (Its candidate scan vectorises: 43 % fewer instructions with AVX2.)
FACET_SIMD_CLONES void LineExtractor::findIntersections(const OrganizedCloud& cloud, const PlaneSegmentation& planes,
                                                        LineSet* out) {
  const int W = width_, H = height_;
  const int S = int(planes.segments.size());
  if (S < 2) return;
  const int32_t* lab = planes.labels.ptr<int32_t>(0);
  // Only pairs that can make a crease are collected (marked -1; others -2):
  // normals apart by the minimum angle, and neither centroid on the other's
  // plane (a sliver split off its neighbour, with an ill-determined normal,
  // lies on the neighbour's plane; so does a segment too narrow to tell).
  pair_index_.assign(size_t(S) * size_t(S), -2);
  const double cos_min = std::cos(opt_.min_intersection_angle_deg * kDegToRad);
  const double k = opt_.min_centroid_offset_sigmas;
  for (int a = 0; a < S; ++a)
    for (int b = a + 1; b < S; ++b) {
      const PlaneSegment &A = planes.segments[size_t(a)], &B = planes.segments[size_t(b)];
      if (std::abs(A.n_camera.dot(B.n_camera)) > cos_min) continue;
      if (std::abs(B.n_camera.dot(A.centroid_camera_m) - B.rho_m) <=
              k * noise_.sigmaZ(A.centroid_camera_m.z()) ||
          std::abs(A.n_camera.dot(B.centroid_camera_m) - A.rho_m) <=
              k * noise_.sigmaZ(B.centroid_camera_m.z()))
        continue;
      pair_index_[size_t(a) * size_t(S) + size_t(b)] = -1;
    }
  pairs_.clear(), boundary_.clear();
  // Contacts between different segments: right and down neighbours, or
  // across one unlabelled pixel (refinement leaves creases' mixed pixels out).
  auto contact = [&](int a, int b, int i, int j) {
    int side_i = 0;
    if (a > b) std::swap(a, b), side_i = 1;
    int& slot = pair_index_[size_t(a) * size_t(S) + size_t(b)];
    if (slot == -2) return;
    if (slot < 0) slot = int(pairs_.size()), pairs_.push_back({a, b, 0, 0});
    ++pairs_[size_t(slot)].count;
    boundary_.push_back({slot, 2 * i + side_i});  // side 0: segment a
    boundary_.push_back({slot, 2 * j + (1 - side_i)});
  };
  for (int v = 0; v < H; ++v) {
    const int32_t* row = lab + size_t(v) * W;
    // Candidates, branch-free (vectorised): labelled, and the right or the
    // lower neighbour (the one after when that is unlabelled) is another
    // segment. Segment interiors and their noise holes go at memory speed.
    uint8_t* cand = row_flags_.data();
    if (v + 2 < H && W >= 3) {
      const int32_t *d1 = row + W, *d2 = row + 2 * W;
      for (int u = 0; u + 2 < W; ++u) {
        // Selects by masks (all ones where negative), so the loop has no branch.
        const int32_t l = row[u], r1 = row[u + 1], r2 = row[u + 2], e1 = d1[u], e2 = d2[u];
        const int32_t mr = -int32_t(r1 < 0), md = -int32_t(e1 < 0);
        const int32_t r = (r1 & ~mr) | (r2 & mr), d = (e1 & ~md) | (e2 & md);
        cand[u] = uint8_t((l >= 0) & (((r >= 0) & (r != l)) | ((d >= 0) & (d != l))));
      }
      cand[W - 2] = cand[W - 1] = 1;  // the careful path checks the bounds
    } else {
      for (int u = 0; u < W; ++u) cand[u] = uint8_t(row[u] >= 0);
    }
    for (int u = 0; u < W; ++u) {
      if ((u & 7) == 0 && u + 8 <= W) {
        uint64_t word;
        std::memcpy(&word, cand + u, 8);
        if (word == 0) {
          u += 7;
          continue;
        }
      }
      if (!cand[u]) continue;
      const int i = v * W + u;
      const int a = row[u];
      if (a < 0 || a >= S) continue;
      if (u + 1 < W) {
        int j = i + 1, b = lab[j];
        if (b < 0 && u + 2 < W) j = i + 2, b = lab[j];
        if (b >= 0 && b < S && b != a) contact(a, b, i, j);
      }
      if (v + 1 < H) {
        int j = i + W, b = lab[j];
        if (b < 0 && v + 2 < H) j = i + 2 * W, b = lab[j];
        if (b >= 0 && b < S && b != a) contact(a, b, i, j);
      }
    }
  }
  // Group the boundary points by pair (counting sort).
  int total = 0;
  for (Pair& p : pairs_) p.begin = total, total += 2 * p.count, p.count = 0;
  pair_points_.resize(size_t(total));
  for (const BoundaryPoint& b : boundary_) {
    Pair& p = pairs_[size_t(b.pair)];
    pair_points_[size_t(p.begin + p.count++)] = b.code;
  }
  for (const Pair& pr : pairs_) {
    if (pr.count < 2 * opt_.min_shared_boundary_px) continue;
    ++out->boundary_pairs;
    intersectPair(cloud, planes, pr, out);
  }
}

void LineExtractor::intersectPair(const OrganizedCloud& cloud, const PlaneSegmentation& planes,
                                  const Pair& pr, LineSet* out) {
  const PlaneSegment &A = planes.segments[size_t(pr.a)], &B = planes.segments[size_t(pr.b)];
  const int W = width_;
  const Eigen::Vector3d d = A.n_camera.cross(B.n_camera).normalized();
  // Origin: the line's point nearest to the first boundary point (any point
  // of the line would do; this one is well inside the image).
  Eigen::Vector3d first = Eigen::Vector3d::Constant(NAN);
  for (int k = 0; k < pr.count && !first.allFinite(); ++k) {
    const int i = pair_points_[size_t(pr.begin + k)] / 2;
    const float* p = cloud.at(i % W, i / W);
    first = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  Eigen::Matrix3d M;
  M.row(0) = A.n_camera.transpose(), M.row(1) = B.n_camera.transpose(), M.row(2) = d.transpose();
  const Eigen::Vector3d o = M.inverse() * Eigen::Vector3d(A.rho_m, B.rho_m, d.dot(first));
  if (!o.allFinite()) return;
  // Inliers: near the line in 3-D (noise along the ray plus a few pixels'
  // footprint across it), so a depth step between the planes fails. Counted
  // per side. Their signed distances to the line's image are kept for the
  // test of each piece below.
  const double c_sigma = opt_.intersection_distance_sigmas * noise_.sigmaZ(1.0);
  const double c_px = opt_.intersection_distance_px / Kw_.fx;
  const Eigen::Vector3d m = o.cross(d);  // normal of the plane through the camera centre and the line
  Eigen::Vector3d l_img(m.x() / Kw_.fx, m.y() / Kw_.fy,
                        m.z() - Kw_.cx * m.x() / Kw_.fx - Kw_.cy * m.y() / Kw_.fy);
  const double l_norm = l_img.head<2>().norm();
  if (!(l_norm > 0)) return;  // the line points at the camera centre
  l_img /= l_norm;            // pixel distance = |l . (u, v, 1)|
  int side_total[2] = {0, 0}, side_in[2] = {0, 0};
  proj_.clear();
  for (int k = 0; k < pr.count; ++k) {
    const int code = pair_points_[size_t(pr.begin + k)], i = code / 2, side = code & 1;
    const float* p = cloud.at(i % W, i / W);
    // Only with labels on invalid pixels (not from PlaneSegmenter).
    if (!(z_[size_t(i)] > 0) || !std::isfinite(p[0]) || !std::isfinite(p[1])) continue;
    const Eigen::Vector3d q = Eigen::Vector3d(p[0], p[1], p[2]) - o;
    ++side_total[side];
    const double along = q.dot(d), z = p[2];
    if ((q - along * d).squaredNorm() > std::pow(c_sigma * z * z + c_px * z, 2)) continue;
    ++side_in[side];
    proj_.push_back({along, l_img.x() * (i % W) + l_img.y() * (i / W) + l_img.z()});
  }
  for (int s = 0; s < 2; ++s)
    if (side_in[s] < opt_.min_inlier_fraction * side_total[s]) return;
  std::sort(proj_.begin(), proj_.end(),
            [](const Projection& a, const Projection& b) { return a.along_m < b.along_m; });
  // Pieces: split where consecutive projections are more than the gap apart
  // in the image.
  const double q = opt_.extent_percentile;
  size_t begin = 0;
  Eigen::Vector2d prev_px = Eigen::Vector2d::Zero();
  for (size_t k = 0; k <= proj_.size(); ++k) {
    bool split = k == proj_.size();
    Eigen::Vector2d px = prev_px;
    if (!split) {
      const Eigen::Vector3d p = o + proj_[k].along_m * d;
      if (!(p.z() > 0.05)) return;  // the line passes the camera: not a measurement
      px = project(p);
      split = k > begin && (px - prev_px).norm() > opt_.intersection_gap_px;
    }
    if (split) {
      const size_t n = k - begin;
      if (int(n) >= opt_.min_shared_boundary_px && boundaryFollowsImage(begin, k)) {
        const double t0 = proj_[begin + size_t(std::floor(q * double(n - 1)))].along_m;
        const double t1 = proj_[begin + size_t(std::ceil((1 - q) * double(n - 1)))].along_m;
        addIntersection(planes, pr, o, d, t0, t1, int(n), out);
      }
      begin = k;
    }
    prev_px = px;
  }
}

// The shared boundary must run along the line's image: the median signed
// pixel distance of each half of the piece within intersection_image_px (a
// tilt shows as opposite signs). Noise makes a crease's boundary jagged, but
// symmetrically; two noisy far patches whose planes happen to cross near
// their boundary in 3-D rarely share it in the image.
bool LineExtractor::boundaryFollowsImage(size_t begin, size_t end) {
  const size_t half = (end - begin) / 2;
  for (const auto& [b, e] : {std::pair{begin, begin + half}, std::pair{begin + half, end}}) {
    scratch_.clear();
    for (size_t k = b; k < e; ++k) scratch_.push_back(proj_[k].image_px);
    if (scratch_.empty()) return false;
    auto mid = scratch_.begin() + long(scratch_.size() / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.end());
    if (std::abs(*mid) > opt_.intersection_image_px) return false;
  }
  return true;
}

void LineExtractor::addIntersection(const PlaneSegmentation& planes, const Pair& pr, const Eigen::Vector3d& o,
                                    const Eigen::Vector3d& d, double t0, double t1, int support,
                                    LineSet* out) const {
  const PlaneSegment &A = planes.segments[size_t(pr.a)], &B = planes.segments[size_t(pr.b)];
  const Eigen::Vector3d E0 = o + t0 * d, E1 = o + t1 * d;
  const Eigen::Vector2d x0 = project(E0), x1 = project(E1);
  if ((x1 - x0).norm() < opt_.min_length_px || (E1 - E0).norm() < opt_.min_length_m) return;
  // Along-line sigma in metres: endpoint_sigma_px at the local image scale.
  auto sigmaAlong = [&](const Eigen::Vector3d& E, const Eigen::Vector2d& x) {
    const double eps = 1e-3 * std::max(E.z(), 0.1);
    const double px_per_m = (project(E + eps * d) - x).norm() / eps;
    return opt_.endpoint_sigma_px / std::max(px_per_m, 1e-6);
  };
  // x = (s1, s2, rho) of A, of B, then the two along-line shifts; the
  // perturbed endpoint is the nominal one projected onto the perturbed line.
  Params x = Params::Zero(8);
  ParamCov cov = ParamCov::Zero(8, 8);
  cov.block<3, 3>(0, 0) = A.cov_s1_s2_rho * opt_.plane_covariance_inflation;
  cov.block<3, 3>(3, 3) = B.cov_s1_s2_rho * opt_.plane_covariance_inflation;
  cov(6, 6) = std::pow(sigmaAlong(E0, x0), 2), cov(7, 7) = std::pow(sigmaAlong(E1, x1), 2);
  auto f = [&](const Params& p, Ends* e) {
    const Eigen::Vector3d na = perturbedNormal(A, p(0), p(1)), nb = perturbedNormal(B, p(3), p(4));
    Eigen::Vector3d dd = na.cross(nb);
    if (!(dd.norm() > 1e-6)) return false;
    dd.normalize();
    if (dd.dot(d) < 0) dd = -dd;
    Eigen::Matrix3d M;
    M.row(0) = na.transpose(), M.row(1) = nb.transpose(), M.row(2) = dd.transpose();
    const Eigen::Matrix3d Mi = M.inverse();
    e->head<3>() = Mi * Eigen::Vector3d(A.rho_m + p(2), B.rho_m + p(5), dd.dot(E0)) + p(6) * dd;
    e->tail<3>() = Mi * Eigen::Vector3d(A.rho_m + p(2), B.rho_m + p(5), dd.dot(E1)) + p(7) * dd;
    return e->allFinite();
  };
  LineSegment3D line;
  if (!propagate(f, x, cov, &line)) return;
  line.type = LineType::kIntersection;
  line.p0_px = x0.cast<float>(), line.p1_px = x1.cast<float>();
  line.support_px = support;
  line.segment_a = pr.a, line.segment_b = pr.b;
  out->lines.push_back(line);
}

void LineExtractor::findColourEdges(const cv::Mat& gray, const PlaneSegmentation& planes, bool use_labels,
                                    LineSet* out) {
  if (!use_labels) return;  // colour edges are lifted by a plane: none without segments
  const int W = width_, H = height_;
  const int32_t* lab = planes.labels.ptr<int32_t>(0);
  // Suppressed near depth structure: occluding edge pixels and boundaries
  // between two segments (creases), dilated; and the invalid pixels
  // themselves. Unlabelled pixels inside a plane (noise outliers) are no
  // boundary: they would punch holes into every colour edge.
  suppress_.create(H, W, CV_8UC1);
  for (int v = 0; v < H; ++v) {
    uint8_t* s = suppress_.ptr<uint8_t>(v);
    for (int u = 0; u < W; ++u) {
      const size_t i = size_t(v) * W + u;
      const int l = lab[i];
      const int lr = u + 1 < W ? lab[i + 1] : -1, ld = v + 1 < H ? lab[i + size_t(W)] : -1;
      const bool crease = l >= 0 && ((lr >= 0 && lr != l) || (ld >= 0 && ld != l));
      s[u] = (edge_[i] & kDirBits) || crease ? 255 : 0;
    }
  }
  const int r = opt_.colour_suppress_px;
  if (r > 0)
    cv::dilate(suppress_, suppress_dilated_,
               cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)));
  else
    suppress_.copyTo(suppress_dilated_);
  cv::Canny(gray, canny_, opt_.canny_low, opt_.canny_high, 3, false);
  int kept = 0;
  for (int v = 0; v < H; ++v) {
    const uint8_t* e = canny_.ptr<uint8_t>(v);
    const uint8_t* s = suppress_dilated_.ptr<uint8_t>(v);
    const float* z = &z_[size_t(v) * W];
    for (int u = 0; u < W; ++u) {
      const bool on = e[u] && !s[u] && z[u] > 0;
      edge_[size_t(v) * W + u] = on ? 1 : 0;
      kept += on;
    }
  }
  out->colour_edge_pixels = kept;
  traceChains();
  splitChains(opt_.min_length_px);
  const int S = int(planes.segments.size());
  for (const Piece& piece : pieces_) {
    pts_.clear();
    for (int k = piece.begin; k < piece.end; ++k) {
      const int i = chain_px_[size_t(k)];
      const int l = lab[i];
      pts_.push_back({float(i % W), float(i / W), 1.f / z_[size_t(i)], l < S ? l : -1});
    }
    const int seg = majorityLabel(opt_.snap_min_fraction);
    if (seg < 0) continue;
    ImageFit fit;
    Eigen::Vector2d c, t;
    if (!fitImageLine(&c, &t, &fit) || fit.s_max - fit.s_min < opt_.min_length_px) continue;
    LineSegment3D line;
    if (!finishOnPlane(c, t, fit, planes.segments[size_t(seg)], &line)) continue;
    line.type = LineType::kColour;
    line.support_px = int(pts_.size());
    line.segment_a = seg;
    out->lines.push_back(line);
  }
}

}  // namespace facet::features
