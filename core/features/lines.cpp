// LineExtractor: see lines.h for the method. This file holds the options,
// the per-frame driver, and the occluding edges (edge map, chaining,
// splitting, the robust fit); lines_planes.cpp holds what is derived from
// plane segments (intersections, colour edges, snapping) and the covariance
// propagation. All buffers are members sized in resize(); run() allocates
// only when the image size changes or a frame has more of something than
// every frame before.
#include "core/features/lines.h"
#include "core/features/simd_clones.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace facet::features {

namespace {

// The eight chain directions in circular order (E, SE, S, SW, W, NW, N, NE),
// so the turn between two of them is their circular index distance.
constexpr int kDu8[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDv8[8] = {0, 1, 1, 1, 0, -1, -1, -1};
// The four step directions of the edge bits: +u, -u, +v, -v.
constexpr int kDu4[4] = {1, -1, 0, 0};
constexpr int kDv4[4] = {0, 0, 1, -1};

}  // namespace

void LineExtractorOptions::Check() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("line extractor: ") + what);
  };
  need(step_sigmas > 0 && std::isfinite(step_sigmas), "step_sigmas must be > 0");
  need(step_fraction >= 0 && step_fraction < 1, "step_fraction must be in [0, 1)");
  need(max_gap_px >= 1 && max_gap_px <= 256, "max_gap_px must be in [1, 256]");
  need(split_tolerance_px > 0 && std::isfinite(split_tolerance_px), "split_tolerance_px must be > 0");
  need(min_length_px >= 2, "min_length_px must be >= 2");
  need(min_length_m >= 0 && std::isfinite(min_length_m), "min_length_m must be >= 0");
  need(max_lines >= 1, "max_lines must be >= 1");
  need(outlier_sigmas > 0 && std::isfinite(outlier_sigmas), "outlier_sigmas must be > 0");
  need(snap_min_fraction > 0 && snap_min_fraction <= 1, "snap_min_fraction must be in (0, 1]");
  need(snap_max_residual_sigmas > 0, "snap_max_residual_sigmas must be > 0");
  need(snap_max_incidence_deg > 0 && snap_max_incidence_deg < 90,
       "snap_max_incidence_deg must be in (0, 90)");
  need(endpoint_sigma_px >= 0 && std::isfinite(endpoint_sigma_px), "endpoint_sigma_px must be >= 0");
  need(outline_sigma_px >= 0 && std::isfinite(outline_sigma_px), "outline_sigma_px must be >= 0");
  need(min_intersection_angle_deg > 0 && min_intersection_angle_deg < 90,
       "min_intersection_angle_deg must be in (0, 90)");
  need(min_shared_boundary_px >= 2, "min_shared_boundary_px must be >= 2");
  need(intersection_distance_sigmas >= 0 && intersection_distance_px >= 0 &&
           intersection_distance_sigmas + intersection_distance_px > 0,
       "intersection distance bounds must be >= 0 and not both 0");
  need(min_centroid_offset_sigmas >= 0 && std::isfinite(min_centroid_offset_sigmas),
       "min_centroid_offset_sigmas must be >= 0");
  need(intersection_image_px > 0, "intersection_image_px must be > 0");
  need(min_inlier_fraction > 0 && min_inlier_fraction <= 1, "min_inlier_fraction must be in (0, 1]");
  need(extent_percentile >= 0 && extent_percentile < 0.5, "extent_percentile must be in [0, 0.5)");
  need(intersection_gap_px > 0, "intersection_gap_px must be > 0");
  need(plane_covariance_inflation > 0 && std::isfinite(plane_covariance_inflation),
       "plane_covariance_inflation must be > 0");
  need(canny_low >= 0 && canny_high >= canny_low, "canny thresholds must satisfy 0 <= low <= high");
  need(colour_suppress_px >= 0 && colour_suppress_px <= 32, "colour_suppress_px must be in [0, 32]");
}

const char* toString(LineType type) {
  switch (type) {
    case LineType::kOccluding:
      return "occluding";
    case LineType::kIntersection:
      return "intersection";
    case LineType::kColour:
      return "colour";
  }
  return "unknown";
}

Eigen::Matrix<double, 3, 2> directionTangentBasis(const LineSegment3D& line) {
  Eigen::Vector3d d = line.direction_camera;
  d = d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d m = 0.5 * (line.p0_camera_m + line.p1_camera_m);
  Eigen::Vector3d e1 = m.cross(d);
  if (!(e1.norm() > 1e-9 * std::max(m.norm(), 1e-300))) e1 = d.unitOrthogonal();
  e1.normalize();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = e1;
  B.col(1) = d.cross(e1);
  return B;
}

LineExtractor::LineExtractor(const PinholeIntrinsics& K, const LineExtractorOptions& options,
                             const DepthNoiseOptions& noise)
    : K_(K), Kw_(K), opt_(options), noise_(K, noise) {
  opt_.Check();
  if (!(K.width > 0) || !(K.height > 0)) throw std::invalid_argument("line extractor: empty camera");
  resize(K.width, K.height);
}

void LineExtractor::resize(int width, int height) {
  width_ = std::max(width, 0), height_ = std::max(height, 0);
  // Same camera at another resolution (a scaled cloud); see run().
  Kw_ = (width_ == K_.width && height_ == K_.height) || width_ == 0 || height_ == 0
            ? K_
            : K_.scaled(width_, height_);
  noise_ = DepthNoiseModel(Kw_, noise_.options());  // sigma_d / (f b) and the lateral terms scale with f
  const size_t n = size_t(width_) * size_t(height_);
  z_.assign(n, 0.f);
  edge_.assign(n, 0);
  row_flags_.assign(size_t(width_) + 1, 0);
  chain_px_.clear(), chain_px_.reserve(n / 8 + 16);
  chain_begin_.clear(), chain_begin_.reserve(n / 64 + 16);
  fwd_.reserve(size_t(width_ + height_) * 2), bwd_.reserve(size_t(width_ + height_) * 2);
  pts_.reserve(size_t(width_ + height_) * 2);
  scratch_.reserve(size_t(width_ + height_) * 4);
  boundary_.reserve(n / 8 + 16), pair_points_.reserve(n / 8 + 16), proj_.reserve(n / 8 + 16);
}

Eigen::Vector3d LineExtractor::ray(double u, double v) const {
  return Eigen::Vector3d((u - Kw_.cx) / Kw_.fx, (v - Kw_.cy) / Kw_.fy, 1.0);
}

Eigen::Vector2d LineExtractor::project(const Eigen::Vector3d& p) const {
  return Eigen::Vector2d(Kw_.fx * p.x() / p.z() + Kw_.cx, Kw_.fy * p.y() / p.z() + Kw_.cy);
}

// (Its candidate scan vectorises: 24 % fewer instructions with AVX2.)
FACET_SIMD_CLONES void LineExtractor::findOccludingEdges(const PlaneSegmentation& planes, bool use_labels,
                                                         LineSet* out) {
  const int W = width_, H = height_;
  const int32_t* lab = use_labels ? planes.labels.ptr<int32_t>(0) : nullptr;
  // Step test z_far - z_near > max(frac z_near, k sigma_d / (f b) z_near z_far)
  // (a disparity difference of k sigma_d for the second term), no division.
  const float frac = float(opt_.step_fraction);
  const float kc = float(opt_.step_sigmas * noise_.sigmaZ(1.0));
  auto isStep = [frac, kc](float z_near, float z_far) {
    const float d = z_far - z_near;
    return d > frac * z_near && d > kc * z_near * z_far;
  };
  int edges = 0;
  std::fill(edge_.begin(), edge_.end(), uint8_t(0));
  for (int v = 0; v < H; ++v) {
    // Candidates, branch-free (vectorised): a valid pixel with an invalid
    // 4-neighbour or one farther by frac z. The rest cannot be edges. Border
    // pixels always take the careful path.
    uint8_t* cand = row_flags_.data();
    const float* zr = &z_[size_t(v) * W];
    // The labels are only read at steps, scattered: fetch the row after next
    // meanwhile (they are cold when the segmentation ran on another frame).
    if (lab && v + 2 < H)
      for (int u = 0; u < W; u += 16) __builtin_prefetch(lab + size_t(v + 2) * W + u);
    for (int u = 0; u < W; ++u) cand[u] = zr[u] > 0;
    if (v > 0 && v + 1 < H) {
      const float *zu = zr - W, *zd = zr + W;
      for (int u = 1; u + 1 < W; ++u) {
        const float z = zr[u];
        const float mn = std::min(std::min(zr[u - 1], zr[u + 1]), std::min(zu[u], zd[u]));
        const float mx = std::max(std::max(zr[u - 1], zr[u + 1]), std::max(zu[u], zd[u]));
        cand[u] = uint8_t((z > 0) & ((mn <= 0) | (mx - z > frac * z)));
      }
    }
    for (int u = 0; u < W; ++u) {
      if ((u & 7) == 0 && u + 8 <= W) {  // most words hold no candidate
        uint64_t word;
        std::memcpy(&word, cand + u, 8);
        if (word == 0) {
          u += 7;
          continue;
        }
      }
      if (!cand[u]) continue;
      const size_t i = size_t(v) * W + u;
      const float z = z_[i];
      uint8_t bits = 0;
      for (int k = 0; k < 4; ++k) {
        int uu = u + kDu4[k], vv = v + kDv4[k];
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;  // the border is never a step
        int gap = 0;
        size_t j = size_t(vv) * W + uu;
        bool border = false;
        while (!(z_[j] > 0) && gap < opt_.max_gap_px) {
          uu += kDu4[k], vv += kDv4[k], ++gap;
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) {
            border = true;
            break;
          }
          j = size_t(vv) * W + uu;
        }
        if (border) continue;  // only invalid pixels up to the border: unknown, not a step
        const float zq = z_[j];
        if (!(zq > 0)) {
          if (opt_.invalid_is_far) bits |= uint8_t(1 << k);
          continue;
        }
        if (!isStep(z, zq)) continue;
        if (lab && lab[i] >= 0 && lab[j] == lab[i]) continue;  // one plane segment: a grazing surface
        // Flying pixel: p is itself the far side of a step from its inner
        // neighbour, so it mixes both depths; the inner neighbour is the edge.
        const int ub = u - kDu4[k], vb = v - kDv4[k];
        if (ub >= 0 && vb >= 0 && ub < W && vb < H) {
          const float zb = z_[size_t(vb) * W + ub];
          if (zb > 0 && isStep(zb, z)) continue;
        }
        bits |= uint8_t(1 << k);
      }
      edge_[i] = bits;
      edges += bits != 0;
    }
  }
  out->edge_pixels = edges;
}

void LineExtractor::run(const OrganizedCloud& cloud, const PlaneSegmentation& planes, const cv::Mat& gray,
                        LineSet* out) {
  out->lines.clear();
  out->edge_pixels = out->chains = out->boundary_pairs = out->colour_edge_pixels = out->candidates = 0;
  const int W = cloud.width, H = cloud.height;
  if (W <= 0 || H <= 0 || cloud.xyz_m.size() < size_t(W) * size_t(H) * 3) return;
  if (W != width_ || H != height_) resize(W, H);
  // Depth only, contiguous: 0 marks invalid (NaN, non-positive or absurd).
  // (x and y are only read where they are checked.)
  const size_t n = size_t(W) * size_t(H);
  const float* xyz = cloud.xyz_m.data();
  for (size_t i = 0; i < n; ++i) {
    const float z = xyz[3 * i + 2];
    z_[i] = z > 0 && z < 1e4f ? z : 0.f;
  }
  const cv::Mat& L = planes.labels;
  const bool use_labels =
      L.type() == CV_32SC1 && L.rows == H && L.cols == W && L.isContinuous() && !planes.segments.empty();
  findOccludingEdges(planes, use_labels, out);
  traceChains();
  out->chains = int(chain_begin_.size()) - 1;
  splitChains(opt_.min_length_px);
  for (const Piece& piece : pieces_) fitOccluding(piece, planes, use_labels, out);
  if (use_labels) findIntersections(cloud, planes, out);
  if (opt_.colour_edges && gray.type() == CV_8UC1 && gray.rows == H && gray.cols == W)
    findColourEdges(gray, planes, use_labels, out);
  out->candidates = int(out->lines.size());
  std::sort(out->lines.begin(), out->lines.end(),
            [](const LineSegment3D& a, const LineSegment3D& b) { return a.length_m > b.length_m; });
  if (int(out->lines.size()) > opt_.max_lines) out->lines.resize(size_t(opt_.max_lines));
}

// Follows unvisited mask pixels from `start`, always taking the neighbour
// that turns least from the previous step (4-neighbours first when there is
// none yet), so a staircase becomes one diagonal run and the pixels it skips
// form short chains that are dropped later.
void LineExtractor::follow(int start, int first_dir, std::vector<int>* path) {
  const int W = width_, H = height_;
  int cur = start, prev = first_dir;
  for (;;) {
    const int u = cur % W, v = cur / W;
    int best = -1, best_dir = -1, best_score = 1 << 30;
    for (int d = 0; d < 8; ++d) {
      const int uu = u + kDu8[d], vv = v + kDv8[d];
      if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
      const int j = vv * W + uu;
      const uint8_t m = edge_[size_t(j)];
      if (!(m & kDirBits) || (m & kVisited)) continue;
      int score = d & 1;  // diagonal
      if (prev >= 0) {
        const int t = std::abs(d - prev);
        score += 2 * std::min(t, 8 - t);
      }
      if (score < best_score) best = j, best_dir = d, best_score = score;
    }
    if (best < 0) return;
    edge_[size_t(best)] |= kVisited;
    path->push_back(best);
    cur = best, prev = best_dir;
  }
}

void LineExtractor::traceChains() {
  chain_px_.clear(), chain_begin_.clear();
  const int n = width_ * height_;
  for (int i = 0; i < n; ++i) {
    // Edge pixels are a few percent: skip empty 8-byte words.
    if ((i & 7) == 0 && i + 8 <= n) {
      uint64_t word;
      std::memcpy(&word, &edge_[size_t(i)], 8);
      if (word == 0) {
        i += 7;
        continue;
      }
    }
    const uint8_t m = edge_[size_t(i)];
    if (!(m & kDirBits) || (m & kVisited)) continue;
    edge_[size_t(i)] |= kVisited;
    fwd_.clear(), bwd_.clear();
    follow(i, -1, &fwd_);
    // The other way from the start, continuing straight backwards.
    int back_dir = -1;
    if (!fwd_.empty()) {
      const int du = fwd_[0] % width_ - i % width_, dv = fwd_[0] / width_ - i / width_;
      for (int d = 0; d < 8; ++d)
        if (kDu8[d] == -du && kDv8[d] == -dv) back_dir = d;
    }
    follow(i, back_dir, &bwd_);
    chain_begin_.push_back(int(chain_px_.size()));
    chain_px_.insert(chain_px_.end(), bwd_.rbegin(), bwd_.rend());
    chain_px_.push_back(i);
    chain_px_.insert(chain_px_.end(), fwd_.begin(), fwd_.end());
  }
  chain_begin_.push_back(int(chain_px_.size()));
}

// Douglas-Peucker on each chain: split at the pixel farthest from the chord
// (from the first pixel, for a closed loop) until straight within the
// tolerance. Neighbouring pieces share the split pixel.
void LineExtractor::splitChains(int min_px) {
  pieces_.clear();
  const int W = width_;
  const double tol = opt_.split_tolerance_px;
  for (size_t c = 0; c + 1 < chain_begin_.size(); ++c) {
    if (chain_begin_[c + 1] - chain_begin_[c] < min_px) continue;
    stack_.clear();
    stack_.push_back({chain_begin_[c], chain_begin_[c + 1]});
    while (!stack_.empty()) {
      const Piece p = stack_.back();
      stack_.pop_back();
      if (p.end - p.begin < min_px) continue;
      const int a = chain_px_[size_t(p.begin)], b = chain_px_[size_t(p.end - 1)];
      const double x0 = a % W, y0 = a / W, dx = b % W - x0, dy = b / W - y0;
      const double len = std::hypot(dx, dy);
      double worst = -1;
      int at = -1;
      for (int k = p.begin + 1; k + 1 < p.end; ++k) {
        const int q = chain_px_[size_t(k)];
        const double qx = q % W - x0, qy = q / W - y0;
        const double dist = len >= 1 ? std::abs(qx * dy - qy * dx) / len : std::hypot(qx, qy);
        if (dist > worst) worst = dist, at = k;
      }
      if (at >= 0 && worst > tol) {
        stack_.push_back({p.begin, at + 1});
        stack_.push_back({at, p.end});
      } else {
        pieces_.push_back(p);
      }
    }
  }
}

bool LineExtractor::fitImageLine(Eigen::Vector2d* c, Eigen::Vector2d* t, ImageFit* fit) const {
  const size_t N = pts_.size();
  if (N < 2) return false;
  double mu = 0, mv = 0;
  for (const Point2& p : pts_) mu += p.u, mv += p.v;
  mu /= double(N), mv /= double(N);
  double sxx = 0, sxy = 0, syy = 0;
  for (const Point2& p : pts_) {
    const double x = p.u - mu, y = p.v - mv;
    sxx += x * x, sxy += x * y, syy += y * y;
  }
  // Principal direction of the 2 x 2 scatter in closed form.
  const double theta = 0.5 * std::atan2(2 * sxy, sxx - syy);
  *c = Eigen::Vector2d(mu, mv);
  *t = Eigen::Vector2d(std::cos(theta), std::sin(theta));
  const Eigen::Vector2d nrm(-t->y(), t->x());
  double lat2 = 0, ss = 0, lo = 1e300, hi = -1e300;
  for (const Point2& p : pts_) {
    const Eigen::Vector2d q(p.u - mu, p.v - mv);
    const double s = t->dot(q), l = nrm.dot(q);
    lat2 += l * l, ss += s * s, lo = std::min(lo, s), hi = std::max(hi, s);
  }
  // Pixel centres quantise the edge position: at least 1 / sqrt(12) px.
  fit->sigma_l = std::max(std::sqrt(lat2 / double(std::max<size_t>(N - 2, 1))), 0.3);
  fit->s_min = lo, fit->s_max = hi, fit->sum_s2 = ss;
  return ss > 0 && hi > lo;
}

void LineExtractor::fitOccluding(const Piece& piece, const PlaneSegmentation& planes, bool use_labels,
                                 LineSet* out) {
  const int W = width_, H = height_;
  const int32_t* lab = use_labels ? planes.labels.ptr<int32_t>(0) : nullptr;
  const int S = int(planes.segments.size());
  pts_.clear();
  for (int k = piece.begin; k < piece.end; ++k) {
    const int i = chain_px_[size_t(k)];
    const int u = i % W, v = i / W;
    int label = -1;
    if (lab) {
      label = lab[i];
      // Edge pixels are often left out of their segment (noisy, mixed), so
      // look one and two pixels inwards, away from the step.
      const uint8_t bits = edge_[size_t(i)] & kDirBits;
      for (int d = 0; d < 4 && label < 0; ++d) {
        if (!(bits & (1 << d))) continue;
        for (int r = 1; r <= 2 && label < 0; ++r) {
          const int uu = u - r * kDu4[d], vv = v - r * kDv4[d];
          if (uu >= 0 && vv >= 0 && uu < W && vv < H) label = lab[size_t(vv) * W + uu];
        }
      }
      if (label >= S) label = -1;
    }
    pts_.push_back({float(u), float(v), 1.f / z_[size_t(i)], label});
  }
  Eigen::Vector2d c, t;
  ImageFit fit;
  if (!fitImageLine(&c, &t, &fit) || fit.s_max - fit.s_min < opt_.min_length_px) return;
  fit.sigma_systematic_px = opt_.outline_sigma_px;
  const int N = int(pts_.size());
  const double sigma_w = noise_.sigmaZ(1.0);  // inverse-depth noise, 1/m, the same at every depth

  LineSegment3D line;
  line.type = LineType::kOccluding;
  line.support_px = N;
  // Snap onto the near-side plane segment when most pixels are on it and
  // their inverse depths agree with it.
  const int k = opt_.snap_to_plane ? majorityLabel(opt_.snap_min_fraction) : -1;
  if (k >= 0 && planeAgrees(planes.segments[size_t(k)], opt_.snap_max_residual_sigmas)) {
    if (finishOnPlane(c, t, fit, planes.segments[size_t(k)], &line)) {
      line.segment_a = k;
      out->lines.push_back(line);
      return;
    }
    line = LineSegment3D{};  // seen at grazing incidence: fall back to the pixels' depths
    line.type = LineType::kOccluding;
    line.support_px = N;
  }
  double a, b;
  Eigen::Matrix2d cov_ab;
  if (!fitInverseDepth(c, t, sigma_w, &a, &b, &cov_ab, &fit) || fit.s_max - fit.s_min < opt_.min_length_px) return;
  if (finishInverseDepth(c, t, fit, a, b, cov_ab, &line)) out->lines.push_back(line);
}

int LineExtractor::majorityLabel(double min_fraction) const {
  // A piece touches one to three segments: a short list beats a per-segment array.
  int ids[8], counts[8], used = 0;
  for (const Point2& p : pts_) {
    if (p.label < 0) continue;
    int j = 0;
    while (j < used && ids[j] != p.label) ++j;
    if (j == used) {
      if (used == 8) continue;
      ids[used] = p.label, counts[used++] = 0;
    }
    ++counts[j];
  }
  int best = -1;
  for (int j = 0; j < used; ++j)
    if (best < 0 || counts[j] > counts[best]) best = j;
  if (best < 0 || counts[best] < min_fraction * double(pts_.size())) return -1;
  return ids[best];
}

// The plane must explain the edge pixels' inverse depths: the medians of
// the signed residuals of both halves of the piece (a tilt shows as opposite
// signs) within `sigmas` standard errors of a median, the scale being the
// noise model's or the residuals' own, whichever is larger. A fixed bound
// on single readings would be 4 cm at 3 m and let a shelf board snap onto
// the back panel behind it.
bool LineExtractor::planeAgrees(const PlaneSegment& plane, double sigmas) {
  const size_t N = pts_.size();
  if (N < 4) return false;
  scratch_.resize(N);
  for (size_t i = 0; i < N; ++i) {
    const Eigen::Vector3d r = ray(pts_[i].u, pts_[i].v);
    scratch_[i] = double(pts_[i].w) - plane.n_camera.dot(r) / plane.rho_m;  // 1/z on the plane
  }
  auto medianOf = [](std::vector<double>::iterator b, std::vector<double>::iterator e) {
    auto m = b + (e - b) / 2;
    std::nth_element(b, m, e);
    return *m;
  };
  const size_t h = N / 2;
  const double m0 = medianOf(scratch_.begin(), scratch_.begin() + long(h));
  const double m1 = medianOf(scratch_.begin() + long(h), scratch_.end());
  for (size_t i = 0; i < N; ++i) scratch_[i] = std::abs(scratch_[i] - (i < h ? m0 : m1));
  const double mad = medianOf(scratch_.begin(), scratch_.end());
  const double scale = std::max(noise_.sigmaZ(1.0), 1.4826 * mad);
  // Standard error of a median of n Gaussian samples: 1.25 sigma / sqrt(n).
  const double tol = sigmas * 1.25 * scale / std::sqrt(double(h));
  return std::abs(m0) <= tol && std::abs(m1) <= tol;
}

// Inverse depth along the 2-D line, w = a + b s (s from the centroid c):
// iteratively reweighted least squares with Tukey's biweight, the scale
// being the noise model's or the residuals' (MAD), whichever is larger.
bool LineExtractor::fitInverseDepth(const Eigen::Vector2d& c, const Eigen::Vector2d& t, double sigma_w,
                                    double* a_out, double* b_out, Eigen::Matrix2d* cov_ab, ImageFit* fit) {
  const size_t N = pts_.size();
  if (N < 3) return false;
  // Start: the medians of the two halves (chain order runs along the line).
  auto sOf = [&](const Point2& p) { return t.x() * (p.u - c.x()) + t.y() * (p.v - c.y()); };
  auto medianOf = [this](size_t from, size_t to, bool use_s, const Eigen::Vector2d& cc,
                         const Eigen::Vector2d& tt) {
    scratch_.clear();
    for (size_t i = from; i < to; ++i)
      scratch_.push_back(use_s ? tt.x() * (pts_[i].u - cc.x()) + tt.y() * (pts_[i].v - cc.y())
                               : double(pts_[i].w));
    auto mid = scratch_.begin() + long(scratch_.size() / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.end());
    return *mid;
  };
  const size_t h = N / 2;
  const double w0 = medianOf(0, h, false, c, t), w1 = medianOf(h, N, false, c, t);
  const double s0 = medianOf(0, h, true, c, t), s1 = medianOf(h, N, true, c, t);
  double b = std::abs(s1 - s0) > 1 ? (w1 - w0) / (s1 - s0) : 0;
  double a = 0.5 * (w0 + w1) - b * 0.5 * (s0 + s1);
  double scale = sigma_w;
  for (int iter = 0; iter < 5; ++iter) {
    scratch_.clear();
    for (const Point2& p : pts_) scratch_.push_back(std::abs(double(p.w) - a - b * sOf(p)));
    auto mid = scratch_.begin() + long(N / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.end());
    scale = std::max(sigma_w, 1.4826 * *mid);
    const double cutoff = 4.685 * scale;
    double sw = 0, sws = 0, swss = 0, sww = 0, swsw = 0;
    for (const Point2& p : pts_) {
      const double s = sOf(p), r = double(p.w) - a - b * s;
      if (std::abs(r) >= cutoff) continue;
      const double q = 1 - (r / cutoff) * (r / cutoff), wt = q * q;
      sw += wt, sws += wt * s, swss += wt * s * s, sww += wt * p.w, swsw += wt * s * p.w;
    }
    const double det = sw * swss - sws * sws;
    if (!(det > 0)) return false;
    a = (swss * sww - sws * swsw) / det;
    b = (sw * swsw - sws * sww) / det;
  }
  // Final unweighted least squares over the inliers, and its covariance.
  double n = 0, ss = 0, sss = 0, sw = 0, ssw = 0;
  for (const Point2& p : pts_) {
    const double s = sOf(p);
    if (std::abs(double(p.w) - a - b * s) > opt_.outlier_sigmas * scale) continue;
    n += 1, ss += s, sss += s * s, sw += p.w, ssw += s * p.w;
  }
  if (n < std::max(3.0, 0.5 * double(N))) return false;
  const double det = n * sss - ss * ss;
  if (!(det > 0)) return false;
  a = (sss * sw - ss * ssw) / det;
  b = (n * ssw - ss * sw) / det;
  double r2 = 0, s_lo = fit->s_max, s_hi = fit->s_min;
  for (const Point2& p : pts_) {
    const double s = sOf(p), r = double(p.w) - a - b * s;
    if (std::abs(r) > opt_.outlier_sigmas * scale) continue;
    r2 += r * r;
    s_lo = std::min(s_lo, s), s_hi = std::max(s_hi, s);
  }
  fit->s_min = std::max(fit->s_min, s_lo), fit->s_max = std::min(fit->s_max, s_hi);
  const double sigma = std::max(sigma_w, std::sqrt(r2 / std::max(n - 2, 1.0)));
  Eigen::Matrix2d info;
  info << n, ss, ss, sss;
  *cov_ab = sigma * sigma * info.inverse();
  *a_out = a, *b_out = b;
  return cov_ab->allFinite();
}

}  // namespace facet::features
