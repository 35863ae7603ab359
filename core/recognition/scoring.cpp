// Hypothesis evaluation (the independent surface model, extended to offsets
// and lines) and the weighted least-squares refinement of a pose.
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "core/recognition/recognizer_internal.h"

namespace facet::recognition {

using detail::PreparedLine;
using detail::PreparedModel;
using detail::PreparedSurface;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kLog2Pi = 1.8378770664093453;  // ln(2 pi)
constexpr double kChi2_2 = 9.21, kChi2_1 = 6.63;  // 99 % gates

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// The query surface's extent box, moved into the model surface's plane
// coordinates, overlaps the model surface's box within `margin`.
bool overlaps(const PreparedSurface& q, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
              const PreparedSurface& m, double margin) {
  const Eigen::Vector3d c = R * q.c + t - m.c, ex = R * q.ex, ey = R * q.ey;
  const double cx = m.ex.dot(c), cy = m.ey.dot(c);
  const double axx = m.ex.dot(ex), axy = m.ex.dot(ey), ayx = m.ey.dot(ex), ayy = m.ey.dot(ey);
  double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
  for (int k = 0; k < 4; ++k) {
    const double a = q.ext[k & 1 ? 1 : 0], b = q.ext[k & 2 ? 3 : 2];
    const double x = cx + axx * a + axy * b, y = cy + ayx * a + ayy * b;
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  return !(x0 > m.ext[1] + margin || x1 < m.ext[0] - margin || y0 > m.ext[3] + margin || y1 < m.ext[2] - margin);
}

struct SurfaceResidual {
  Eigen::Vector2d s;    // normal in the model surface's frame
  Eigen::Matrix2d C;    // its covariance
  double e = 0, v = 0;  // offset at the query centroid and its variance
};

SurfaceResidual surfaceResidual(const PreparedSurface& q, const PreparedSurface& m, const Eigen::Matrix3d& R,
                                const Eigen::Vector3d& t, double floor_n2, double floor_o2) {
  SurfaceResidual r;
  const Eigen::Vector3d v = m.Rt * (R * q.n);
  r.s = Eigen::Vector2d(v.x(), v.y()) / v.z();
  // The query's (s1, s2) axes seen in the model surface's frame.
  const Eigen::Matrix3d A3 = m.Rt * R;
  Eigen::Matrix2d A;
  A << A3.row(0).dot(q.ex), A3.row(0).dot(q.ey), A3.row(1).dot(q.ex), A3.row(1).dot(q.ey);
  r.C = m.cov_n + A * q.cov_n * A.transpose() + floor_n2 * Eigen::Matrix2d::Identity();
  const Eigen::Vector3d c = R * q.c + t;
  r.e = m.n.dot(c) - m.rho;
  r.v = m.varianceAt(c) + q.var_centroid + floor_o2;
  return r;
}

struct LineResidual {
  Eigen::Vector2d d, p;  // direction and position perpendicular to the model line
  Eigen::Matrix2d Cd, Cp;
  double sign = 1;
};

// A query line moved by (R, t), with its covariances rotated once per hypothesis.
struct MovedLine {
  Eigen::Vector3d u, mid;
  Eigen::Matrix3d cov_dir, cov_mid;
};

MovedLine moveLine(const PreparedLine& q, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  return {R * q.u, R * q.mid + t, R * q.cov_dir * R.transpose(), R * q.cov_mid * R.transpose()};
}

LineResidual lineResidual(const MovedLine& q, const PreparedLine& m, double floor_n2, double floor_o2) {
  LineResidual r;
  r.sign = q.u.dot(m.u) < 0 ? -1.0 : 1.0;
  const Eigen::Matrix<double, 2, 3> Bt = m.B.transpose();
  r.d = Bt * (r.sign * q.u);
  r.Cd = Bt * (m.cov_dir + q.cov_dir) * m.B + floor_n2 * Eigen::Matrix2d::Identity();
  r.p = Bt * (q.mid - m.p0);
  r.Cp = Bt * (m.cov_mid + q.cov_mid) * m.B + floor_o2 * Eigen::Matrix2d::Identity();
  return r;
}

// ln N(x; 0, C) for 2-D x.
double logGauss2(const Eigen::Vector2d& x, const Eigen::Matrix2d& C, double* mahal2) {
  const double det = C.determinant();
  if (!(det > 0)) return -1e30;
  const Eigen::Matrix2d Ci = C.inverse();
  *mahal2 = x.dot(Ci * x);
  return -0.5 * *mahal2 - kLog2Pi - 0.5 * std::log(det);
}

}  // namespace

void Recognizer::Impl::evaluate(const RecognizerOptions& o, Hypothesis* h, bool full) {
  const PreparedModel& M = models[size_t(h->model)];
  const Eigen::Matrix3d R = h->T_model_query.linear();
  const Eigen::Vector3d t = h->T_model_query.translation();
  const double floor_n2 = std::pow(o.normal_floor_deg * kDeg, 2), floor_o2 = o.offset_floor_m * o.offset_floor_m;
  const double cos_gate = std::cos(15 * kDeg);
  const double ln_offset_range = std::log(o.offset_range_m), ln_line_area = 2 * std::log(o.line_range_m);
  const auto& qs = query.surfaces;
  // Surfaces: every gated pair with a positive LLR, then one-to-one, best first.
  cands.clear();
  // The first pass scores the most informative query surfaces only.
  const size_t nq_eval = full ? qs.size() : std::min(qs.size(), size_t(o.first_pass_surfaces));
  for (size_t i = 0; i < nq_eval; ++i) {
    const Eigen::Vector3d nq = R * qs[i].n, cq = R * qs[i].c + t;
    const size_t nm_eval = full ? M.planes.size() : M.own;
    for (size_t j = 0; j < nm_eval; ++j) {
      const auto& mpl = M.planes[j];
      if (nq.x() * mpl.nx + nq.y() * mpl.ny + nq.z() * mpl.nz < cos_gate) continue;
      const PreparedSurface& ms = M.surfaces[j];
      // The offset gate first: it needs no normal covariance.
      const double e = mpl.nx * cq.x() + mpl.ny * cq.y() + mpl.nz * cq.z() - mpl.rho;
      if (e * e > kChi2_1 * (ms.varianceAt(cq) + qs[i].var_centroid + floor_o2)) continue;
      const SurfaceResidual r = surfaceResidual(qs[i], ms, R, t, floor_n2, floor_o2);
      double m2 = 0;
      const double ln_n = logGauss2(r.s, r.C, &m2);
      if (m2 > kChi2_2) continue;
      if (!overlaps(qs[i], R, t, ms, o.overlap_margin_m)) continue;
      float sim = -1;
      if (qs[i].descriptor && ms.descriptor) {
        sim = similarityOf(h->model, int(i), int(j));
      }
      FeatureMatch fm;
      fm.query = int(i), fm.model = int(j);
      if (j >= M.own) fm.neighbour_model = M.neighbour_of[j - M.own].first, fm.neighbour_surface = M.neighbour_of[j - M.own].second;
      fm.direction_llr = float(ln_n + kLog2Pi);  // unmatched normal: 1 / (2 pi)
      fm.position_llr = float(-0.5 * r.e * r.e / r.v - 0.5 * (kLog2Pi + std::log(r.v)) + ln_offset_range);
      fm.direction_mahal2 = float(m2), fm.position_mahal2 = float(r.e * r.e / r.v);
      fm.similarity = sim;
      if (sim >= 0 && o.descriptor_weight > 0)
        fm.descriptor_llr = float(o.descriptor_weight * std::clamp(6.0 * (sim - 0.42), -2.0, 3.0));
      const double llr = fm.llr();
      if (llr > 0) cands.push_back({int(i), int(j), llr, fm});
    }
  }
  auto assign = [&](size_t nq, size_t nm, std::vector<FeatureMatch>* out) {
    std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.llr > b.llr; });
    used_q.assign(nq, 0), used_m.assign(nm, 0);
    out->clear();
    double s = 0;
    for (const auto& c : cands) {
      if (used_q[size_t(c.i)] || used_m[size_t(c.j)]) continue;
      used_q[size_t(c.i)] = used_m[size_t(c.j)] = 1;
      out->push_back(c.m);
      s += c.llr;
    }
    return s;
  };
  double score = assign(qs.size(), M.surfaces.size(), &h->surfaces);
  h->lines.clear();
  h->contradicted.clear();
  h->free_space_llr = 0;
  if (!full) {
    h->score = score;
    return;
  }
  if (o.use_lines) {
    cands.clear();
    const double cos_line = std::cos(10 * kDeg);
    for (size_t i = 0; i < query.lines.size(); ++i) {
      const PreparedLine& ql = query.lines[i];
      const Eigen::Vector3d u = R * ql.u, a = R * ql.p0 + t, b = R * ql.p1 + t;
      bool moved = false;
      MovedLine mq;
      for (size_t j = 0; j < M.lines.size(); ++j) {
        const PreparedLine& ml = M.lines[j];
        if (std::abs(u.dot(ml.u)) < cos_line) continue;
        // Overlap along the model line.
        double sa = ml.u.dot(a - ml.p0), sb = ml.u.dot(b - ml.p0);
        if (sa > sb) std::swap(sa, sb);
        const double overlap = std::min(sb, ml.length) - std::max(sa, 0.0);
        if (overlap < std::min(0.1, 0.3 * std::min(ql.length, ml.length))) continue;
        if (!moved) mq = moveLine(ql, R, t), moved = true;
        const LineResidual r = lineResidual(mq, ml, floor_n2, floor_o2);
        double md = 0, mpos = 0;
        const double ln_d = logGauss2(r.d, r.Cd, &md);
        if (md > kChi2_2) continue;
        const double ln_p = logGauss2(r.p, r.Cp, &mpos);
        if (mpos > kChi2_2) continue;
        FeatureMatch fm;
        fm.query = int(i), fm.model = int(j);
        fm.direction_llr = float(o.line_weight * (ln_d + kLog2Pi));      // unmatched direction: 1 / (2 pi)
        fm.position_llr = float(o.line_weight * (ln_p + ln_line_area));  // unmatched position: uniform over the area
        fm.direction_mahal2 = float(md), fm.position_mahal2 = float(mpos);
        const double llr = fm.llr();
        if (llr > 0) cands.push_back({int(i), int(j), llr, fm});
      }
    }
    score += assign(query.lines.size(), M.lines.size(), &h->lines);
  }
  if (o.free_space_nats > 0) h->free_space_llr = freeSpace(o, *h, &h->contradicted);
  h->score = score + h->free_space_llr;
}

namespace detail {

// The same tests, thresholds and terms as evaluate() above, one pair at a time.
PairGate surfacePairGate(const RecognizerOptions& o, const PreparedSurface& q, const PreparedSurface& m,
                         const Eigen::Matrix3d& R, const Eigen::Vector3d& t, FeatureMatch* fm) {
  const double floor_n2 = std::pow(o.normal_floor_deg * kDeg, 2), floor_o2 = o.offset_floor_m * o.offset_floor_m;
  const Eigen::Vector3d nq = R * q.n, cq = R * q.c + t;
  if (nq.dot(m.n) < std::cos(15 * kDeg)) return PairGate::kDirection;
  const double e = m.n.dot(cq) - m.rho;
  if (e * e > kChi2_1 * (m.varianceAt(cq) + q.var_centroid + floor_o2)) return PairGate::kOffset;
  const SurfaceResidual r = surfaceResidual(q, m, R, t, floor_n2, floor_o2);
  double m2 = 0;
  const double ln_n = logGauss2(r.s, r.C, &m2);
  fm->direction_mahal2 = float(m2), fm->position_mahal2 = float(r.e * r.e / r.v);
  if (m2 > kChi2_2) return PairGate::kDirectionMahal;
  if (!overlaps(q, R, t, m, o.overlap_margin_m)) return PairGate::kOverlap;
  fm->direction_llr = float(ln_n + kLog2Pi);
  fm->position_llr = float(-0.5 * r.e * r.e / r.v - 0.5 * (kLog2Pi + std::log(r.v)) + std::log(o.offset_range_m));
  return PairGate::kPass;
}

PairGate linePairGate(const RecognizerOptions& o, const PreparedLine& q, const PreparedLine& m,
                      const Eigen::Matrix3d& R, const Eigen::Vector3d& t, FeatureMatch* fm) {
  const double floor_n2 = std::pow(o.normal_floor_deg * kDeg, 2), floor_o2 = o.offset_floor_m * o.offset_floor_m;
  const Eigen::Vector3d u = R * q.u, a = R * q.p0 + t, b = R * q.p1 + t;
  if (std::abs(u.dot(m.u)) < std::cos(10 * kDeg)) return PairGate::kDirection;
  double sa = m.u.dot(a - m.p0), sb = m.u.dot(b - m.p0);
  if (sa > sb) std::swap(sa, sb);
  const double overlap = std::min(sb, m.length) - std::max(sa, 0.0);
  if (overlap < std::min(0.1, 0.3 * std::min(q.length, m.length))) return PairGate::kOverlap;
  const LineResidual r = lineResidual(moveLine(q, R, t), m, floor_n2, floor_o2);
  double md = 0, mpos = 0;
  const double ln_d = logGauss2(r.d, r.Cd, &md);
  fm->direction_mahal2 = float(md);
  if (md > kChi2_2) return PairGate::kDirectionMahal;
  const double ln_p = logGauss2(r.p, r.Cp, &mpos);
  fm->position_mahal2 = float(mpos);
  if (mpos > kChi2_2) return PairGate::kPosition;
  fm->direction_llr = float(o.line_weight * (ln_d + kLog2Pi));
  fm->position_llr = float(o.line_weight * (ln_p + 2 * std::log(o.line_range_m)));
  return PairGate::kPass;
}

double descriptorLlr(const RecognizerOptions& o, float h) {
  if (h < 0 || o.descriptor_weight <= 0) return 0;
  return o.descriptor_weight * std::clamp(6.0 * (h - 0.42), -2.0, 3.0);
}

}  // namespace detail

double Recognizer::Impl::freeSpace(const RecognizerOptions& o, const Hypothesis& h,
                                   std::vector<int>* contradicted) const {
  contradicted->clear();
  if (!query_depth) return 0;
  const DepthThumbnail& D = *query_depth;
  const PreparedModel& M = models[size_t(h.model)];
  // Model points into the query frame: p_q = R^T (p_m - t).
  const Eigen::Matrix3f Rt = h.T_model_query.linear().transpose().cast<float>();
  const Eigen::Vector3f tq = -(Rt * h.T_model_query.translation().cast<float>());
  for (size_t j = 0; j < M.own; ++j) {
    const PreparedSurface& s = M.surfaces[j];
    if (!s.samples || s.samples->size() < 4) continue;
    // Facing away from the query camera: it cannot be seen, nor seen through.
    const Eigen::Vector3f c = Rt * s.c.cast<float>() + tq, n = Rt * s.n.cast<float>();
    if (n.dot(c) > 0) continue;
    int visible = 0, through = 0;
    for (const Eigen::Vector3f& pm : *s.samples) {
      const Eigen::Vector3f p = Rt * pm + tq;
      if (p.z() < 0.3f) continue;
      const float fu = D.fx * p.x() / p.z() + D.cx + 0.5f, fv = D.fy * p.y() / p.z() + D.cy + 0.5f;
      if (!(fu >= 0 && fv >= 0 && fu < D.width && fv < D.height)) continue;
      const int u = int(fu), v = int(fv);
      const float d = D.min_depth_m[size_t(v) * D.width + u];
      if (d <= 0) continue;
      ++visible;
      // Clearly behind the sample: a few sigma of Kinect depth plus the
      // block's spread and the pose's own error.
      const float margin = 0.08f + 0.01f * p.z() * p.z();
      through += d > p.z() + margin;
    }
    if (visible >= 4 && 2 * through > visible) contradicted->push_back(int(j));
  }
  return -o.free_space_nats * double(contradicted->size());
}

void Recognizer::Impl::refine(const RecognizerOptions& o, Hypothesis* h) {
  const PreparedModel& M = models[size_t(h->model)];
  const double floor_n2 = std::pow(o.normal_floor_deg * kDeg, 2), floor_o2 = o.offset_floor_m * o.offset_floor_m;
  Eigen::Matrix3d R = h->T_model_query.linear();
  Eigen::Vector3d t = h->T_model_query.translation();
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  for (int iter = 0; iter < 4; ++iter) {
    Mat6 H = Mat6::Zero();
    Vec6 g = Vec6::Zero();
    // Fixed sizes: no allocation per match.
    auto add = [&](const auto& J, const auto& r, const auto& W) {
      H += J.transpose() * W * J;
      g += J.transpose() * W * r;
    };
    for (const FeatureMatch& fm : h->surfaces) {
      const PreparedSurface& q = query.surfaces[size_t(fm.query)];
      const PreparedSurface& m = M.surfaces[size_t(fm.model)];
      const SurfaceResidual r = surfaceResidual(q, m, R, t, floor_n2, floor_o2);
      const Eigen::Vector3d nq = R * q.n, v = m.Rt * nq;
      Eigen::Matrix<double, 2, 3> ds_dv;
      ds_dv << 1 / v.z(), 0, -v.x() / (v.z() * v.z()), 0, 1 / v.z(), -v.y() / (v.z() * v.z());
      Eigen::Matrix<double, 3, 6> J = Eigen::Matrix<double, 3, 6>::Zero();
      J.block<2, 3>(0, 0) = ds_dv * m.Rt * (-skew(nq));
      J.block<1, 3>(2, 0) = m.n.transpose() * (-skew(R * q.c));
      J.block<1, 3>(2, 3) = m.n.transpose();
      const Eigen::Vector3d res(r.s.x(), r.s.y(), r.e);
      Eigen::Matrix3d W = Eigen::Matrix3d::Zero();
      W.block<2, 2>(0, 0) = r.C.inverse();
      W(2, 2) = 1 / r.v;
      add(J, res, W);
    }
    for (const FeatureMatch& fm : h->lines) {
      const PreparedLine& q = query.lines[size_t(fm.query)];
      const PreparedLine& m = M.lines[size_t(fm.model)];
      const LineResidual r = lineResidual(moveLine(q, R, t), m, floor_n2, floor_o2);
      Eigen::Matrix<double, 4, 6> J = Eigen::Matrix<double, 4, 6>::Zero();
      J.block<2, 3>(0, 0) = r.sign * m.B.transpose() * (-skew(R * q.u));
      J.block<2, 3>(2, 0) = m.B.transpose() * (-skew(R * q.mid));
      J.block<2, 3>(2, 3) = m.B.transpose();
      const Eigen::Vector4d res(r.d.x(), r.d.y(), r.p.x(), r.p.y());
      Eigen::Matrix4d W = Eigen::Matrix4d::Zero();
      W.block<2, 2>(0, 0) = r.Cd.inverse();
      W.block<2, 2>(2, 2) = r.Cp.inverse();
      add(J, res, W);
    }
    // Damped: a DoF no match constrains (two plane directions, no line) stays put.
    for (int k = 0; k < 6; ++k) H(k, k) += 1e-6 * H(k, k) + (k < 3 ? 1e-2 : 1e-1);
    const Vec6 dx = -H.ldlt().solve(g);
    if (!dx.allFinite()) break;
    const Eigen::Vector3d w = dx.head<3>();
    const double angle = w.norm();
    const Eigen::Matrix3d dR = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                         : Eigen::Matrix3d::Identity();
    R = dR * R;
    t += dx.tail<3>();  // the Jacobians perturb as exp(w) R p + t + dt
    if (angle < 1e-5 && dx.tail<3>().norm() < 1e-5) break;
  }
  // Re-orthonormalise and re-score from the refined pose.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  R = svd.matrixU() * svd.matrixV().transpose();
  Hypothesis trial = *h;
  trial.T_model_query.linear() = R;
  trial.T_model_query.translation() = t;
  evaluate(o, &trial, true);
  if (trial.score >= h->score) {
    trial.refined = true;
    *h = std::move(trial);
  } else {
    h->refined = true;  // tried; the generation pose explained more
  }
}

}  // namespace facet::recognition
