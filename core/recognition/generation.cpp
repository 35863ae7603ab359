// Hypothesis generation: seed pairs of surface correspondences in order of
// rank, the pose from two correspondences, the last DoF by 1-D evidence
// accumulation (see recognizer.h).
#include <algorithm>
#include <cmath>

#include "core/recognition/recognizer_internal.h"

namespace facet::recognition {

using detail::Pose;
using detail::PreparedLine;
using detail::PreparedModel;
using detail::PreparedSurface;
using detail::SeedPair;
using detail::descriptorLlr;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kVoteBin = 0.02, kVoteRange = 4.0;
constexpr int kVoteBins = int(2 * kVoteRange / kVoteBin) + 1;
// trace(R) = 1 + 2 cos(angle): rotations closer than 3 deg.
const double kCos3DegTrace = 1 + 2 * std::cos(3 * kDeg);

// The rotation taking the query normals (a1, a2) onto the model normals
// (b1, b2): it maps the bisector frame of one pair onto the other's, so the
// angle mismatch of the pairs is split evenly between both normals (the
// least-squares answer for equal weights, without an SVD).
Eigen::Matrix3d alignPair(const Eigen::Vector3d& a1, const Eigen::Vector3d& a2, const Eigen::Vector3d& b1,
                          const Eigen::Vector3d& b2) {
  auto frame = [](const Eigen::Vector3d& n1, const Eigen::Vector3d& n2) {
    Eigen::Matrix3d E;
    E.col(0) = (n1 + n2).normalized();
    E.col(1) = (n1 - n2).normalized();
    E.col(2) = E.col(0).cross(E.col(1));
    return E;
  };
  return frame(b1, b2) * frame(a1, a2).transpose();
}

double normalSigma2(const PreparedSurface& s) { return s.cov_n(0, 0) + s.cov_n(1, 1); }

// Signed distance of surface b's centroid from surface a's plane: a rigid
// invariant of the pair, as long as the centroids are where the surfaces
// are (partial views move them, so only the sign of large ones is used).
double sideOf(const PreparedSurface& a, const PreparedSurface& b) { return a.n.dot(b.c) - a.rho; }

}  // namespace

float Recognizer::Impl::similarityOf(int model, int qi, int mj) {
  const PreparedSurface& q = query.surfaces[qi];
  const PreparedSurface& m = models[model].surfaces[mj];
  if (!q.descriptor || !m.descriptor) return 1.f;
  std::vector<float>& cache = similarity[model];
  const size_t nm = models[model].surfaces.size();
  if (cache.empty()) {
    cache.assign(query.surfaces.size() * nm, NAN);
    similarity_touched.push_back(model);
  }
  float& v = cache[size_t(qi) * nm + mj];
  if (std::isnan(v)) v = descriptors::similarity(*q.descriptor, *m.descriptor);
  return v;
}

void Recognizer::Impl::generate(const RecognizerOptions& opt, std::vector<Hypothesis>* out, RecognitionResult* stats) {
  RecognizerOptions o = opt;
  o.max_hypotheses = int(std::min<long>(o.max_hypotheses, long(o.hypotheses_per_model) * long(models.size())));
  out->clear();
  bins.resize(size_t(kVoteBins));
  for (int m : models_with_poses) poses_of_model[size_t(m)].clear();
  models_with_poses.clear();
  poses_of_model.resize(models.size());
  const auto& qs = query.surfaces;
  const int nq = std::min<int>(int(qs.size()), o.seed_surfaces);
  const double min_angle = o.min_pair_angle_deg * kDeg, floor_angle = o.pair_angle_floor_deg * kDeg;
  // The query's seed pairs, by rank sum.
  struct QPair {
    int i, k;
    double angle, sigma;
  };
  std::vector<std::vector<QPair>> qpairs(size_t(std::max(2 * nq, 1)));
  for (int i = 0; i < nq; ++i)
    for (int k = i + 1; k < nq; ++k) {
      const double angle = std::acos(std::clamp(qs[i].n.dot(qs[k].n), -1.0, 1.0));
      if (angle < min_angle || angle > M_PI - min_angle) continue;
      qpairs[size_t(i + k)].push_back({i, k, angle, std::sqrt(normalSigma2(qs[i]) + normalSigma2(qs[k]))});
    }
  const int max_rank = int(pairs_by_rank.size()) - 1 + int(qpairs.size()) - 1;
  // Elevations (n . g) may differ by about the tolerance's sine.
  const double sin_gravity = std::sin(o.gravity_tolerance_deg * kDeg);
  int attempts = 0;
  const int max_attempts = 8 * o.max_hypotheses;
  auto full = [&] { return int(out->size()) >= o.max_hypotheses || attempts >= max_attempts; };
  // Seed combinations go in order of rank sum, each deferred by
  // seed_levels_per_nat levels per nat its two correspondences' appearance
  // log-likelihood ratios (descriptorLlr) fall short of the best: the ranks
  // say how informative the surfaces are, the appearance how likely the
  // correspondences are right, so the budget goes to likely seeds first.
  // (eps_s, a threshold, prunes only the hopeless: a lighting change lowers
  // true pairs' h, which then come later instead of never.)
  const bool use_appearance = o.eps_s > 0 || (o.seed_levels_per_nat > 0 && o.descriptor_weight > 0);
  const double best_llr = 3 * o.descriptor_weight;
  const int max_defer = int(std::ceil(2 * 5 * o.descriptor_weight * o.seed_levels_per_nat)) + 1;
  for (auto& d : deferred) d.clear();
  if (deferred.size() < size_t(max_rank + max_defer + 1)) deferred.resize(size_t(max_rank + max_defer + 1));
  for (int r = 0; r <= max_rank + max_defer && !full(); ++r) {
    for (const DeferredSeed& d : deferred[size_t(r)]) {
      if (full()) break;
      ++attempts;
      seedHypotheses(o, d.qi, d.qk, *d.mp, d.ja, d.jb, out);
    }
    if (r > max_rank) continue;
    for (int rq = 0; rq < int(qpairs.size()) && rq <= r; ++rq) {
      const int rm = r - rq;
      if (rm >= int(pairs_by_rank.size())) continue;
      const auto& group = pairs_by_rank[size_t(rm)];
      if (group.empty()) continue;
      for (const QPair& qp : qpairs[size_t(rq)]) {
        const double window = 3 * (qp.sigma + 0.05) + floor_angle;  // widest any candidate can pass
        auto lo = std::lower_bound(group.begin(), group.end(), qp.angle - window,
                                   [](const SeedPair& p, double a) { return p.angle_rad < a; });
        for (auto it = lo; it != group.end() && it->angle_rad <= qp.angle + window; ++it) {
          if (full()) break;
          const SeedPair& mp = *it;
          const double sig = std::sqrt(qp.sigma * qp.sigma + double(mp.sigma_rad) * mp.sigma_rad);
          if (std::abs(qp.angle - mp.angle_rad) > 3 * sig + floor_angle) continue;
          ++stats->candidates;
          const PreparedModel& M = models[size_t(mp.model)];
          for (int order = 0; order < 2; ++order) {
            const int ja = order == 0 ? mp.a : mp.b, jb = order == 0 ? mp.b : mp.a;
            const PreparedSurface &qa = qs[qp.i], &qb = qs[qp.k];
            const PreparedSurface &ma = M.surfaces[ja], &mb = M.surfaces[jb];
            // Which side of the other's plane each centroid lies on.
            const double s1 = sideOf(qa, qb), s2 = sideOf(ma, mb), s3 = sideOf(qb, qa), s4 = sideOf(mb, ma);
            if ((std::abs(s1) > 0.3 && std::abs(s2) > 0.3 && (s1 > 0) != (s2 > 0)) ||
                (std::abs(s3) > 0.3 && std::abs(s4) > 0.3 && (s3 > 0) != (s4 > 0)))
              continue;
            // Gravity: each normal's elevation must agree (and the rotation, in seedHypotheses()).
            const bool gravity = !query_gravity.isZero() && !M.gravity.isZero();
            if (gravity && (std::abs(qa.n.dot(query_gravity) - ma.n.dot(M.gravity)) > sin_gravity ||
                            std::abs(qb.n.dot(query_gravity) - mb.n.dot(M.gravity)) > sin_gravity))
              continue;
            int defer = 0;
            if (use_appearance) {
              const float ha = similarityOf(mp.model, qp.i, ja), hb = similarityOf(mp.model, qp.k, jb);
              if (o.eps_s > 0 && (ha < o.eps_s || hb < o.eps_s)) {
                ++stats->pruned_by_descriptor;
                continue;
              }
              const double shortfall = 2 * best_llr - descriptorLlr(o, ha) - descriptorLlr(o, hb);
              defer = std::clamp(int(std::lround(o.seed_levels_per_nat * shortfall)), 0, max_defer);
            }
            if (defer > 0) {
              deferred[size_t(r + defer)].push_back({qp.i, qp.k, &mp, ja, jb});
              continue;
            }
            ++attempts;
            seedHypotheses(o, qp.i, qp.k, mp, ja, jb, out);
          }
        }
      }
    }
  }
}

void Recognizer::Impl::seedHypotheses(const RecognizerOptions& o, int qi, int qk, const SeedPair& mp, int ja, int jb,
                                      std::vector<Hypothesis>* out) {
  // The pose of query surfaces (qi, qk) on model surfaces (ja, jb): the
  // rotation and two translational DoF from the pair, the last DoF by 1-D
  // evidence accumulation along their intersection line.
  const auto& qs = query.surfaces;
  const PreparedModel& M = models[size_t(mp.model)];
  const PreparedSurface &qa = qs[qi], &qb = qs[qk];
  const PreparedSurface &ma = M.surfaces[ja], &mb = M.surfaces[jb];
  const double cos_vote = std::cos(10 * kDeg), sin_cross = std::sin(o.min_pair_angle_deg * kDeg);
  const double floor_o2 = o.offset_floor_m * o.offset_floor_m;
  const bool gravity = !query_gravity.isZero() && !M.gravity.isZero();
  const double cos_gravity = std::cos(o.gravity_tolerance_deg * kDeg);
  Pose P;
  P.R = alignPair(qa.n, qb.n, ma.n, mb.n);
  if (gravity && (P.R * query_gravity).dot(M.gravity) < cos_gravity) return;
  // Translation across the intersection line: n_m . t = rho_m - rho_q for both.
  const double c = ma.n.dot(mb.n);
  const double d1 = ma.rho - qa.rho, d2 = mb.rho - qb.rho;
  const double det = 1 - c * c;
  const double alpha = (d1 - c * d2) / det, beta = (d2 - c * d1) / det;
  const Eigen::Vector3d t0 = alpha * ma.n + beta * mb.n;
  const Eigen::Vector3d dir = ma.n.cross(mb.n).normalized();
  // 1-D evidence accumulation along dir.
  votes.clear();
  // Model planes not parallel to the line; their n . dir and n . t0.
  model_nd.clear();
  for (size_t j = 0; j < M.own; ++j) {
    const auto& mpl = M.planes[j];
    const double nd = mpl.nx * dir.x() + mpl.ny * dir.y() + mpl.nz * dir.z();
    if (std::abs(nd) < sin_cross) continue;
    model_nd.push_back({int(j), nd, mpl.rho - (mpl.nx * t0.x() + mpl.ny * t0.y() + mpl.nz * t0.z())});
  }
  // Each query feature is one observation that matches one model feature at
  // most, so its votes share one unit of weight: a line that runs parallel
  // to five model lines (a room has three line directions) casts five votes
  // of 1/5, not five full ones that outvote the few surfaces that do
  // correspond (synthetic "both" 86.3 -> 89.1 %).
  auto shareOneUnit = [&](size_t first) {
    if (votes.size() <= first + 1) return;
    const double w = 1.0 / double(votes.size() - first);
    for (size_t k = first; k < votes.size(); ++k) votes[k].weight = w;
  };
  for (size_t i = 0; i < qs.size() && !model_nd.empty(); ++i) {
    const Eigen::Vector3d nq = P.R * qs[i].n;
    const size_t first = votes.size();
    for (const auto& mn : model_nd) {
      const auto& mpl = M.planes[size_t(mn.j)];
      if (nq.x() * mpl.nx + nq.y() * mpl.ny + nq.z() * mpl.nz < cos_vote) continue;
      if (o.eps_s > 0 && similarityOf(mp.model, int(i), mn.j) < o.eps_s) continue;
      const double lambda = (mn.rho_minus_t0 - qs[i].rho) / mn.nd;
      const double var = (qs[i].var_centroid + mpl.var_centroid + floor_o2) / (mn.nd * mn.nd);
      votes.push_back({lambda, var, 1.0});
    }
    shareOneUnit(first);
  }
  if (o.use_lines)
    for (const PreparedLine& ql : query.lines) {
      const Eigen::Vector3d u = P.R * ql.u, m = P.R * ql.mid + t0;
      const size_t first = votes.size();
      for (const PreparedLine& ml : M.lines) {
        if (std::abs(u.dot(ml.u)) < cos_vote) continue;
        const Eigen::Vector3d pd = dir - ml.u * ml.u.dot(dir);
        const double pd2 = pd.squaredNorm();
        if (pd2 < sin_cross * sin_cross) continue;
        const double lambda = pd.dot(ml.mid - m) / pd2;
        const double var = (ql.cov_mid.trace() + ml.cov_mid.trace()) / 3 + floor_o2;
        votes.push_back({lambda, var / pd2, 1.0});
      }
      shareOneUnit(first);
    }
  // Up to three values of the last DoF: the fullest bin; when the votes
  // split (a repeated structure along the line), the fullest bin clear of
  // the first holding at least half its weight; and the centred extents (below).
  double lambdas[3] = {0, 0, 0};
  int supports[3] = {0, 0, 0}, n_lambda = 0;
  if (!votes.empty()) {
    // Gaussian votes into 2 cm bins over +-4 m (each vote's own sigma).
    std::fill(bins.begin(), bins.end(), 0.f);
    for (const auto& v : votes) {
      const double sigma = std::sqrt(v.sigma2);
      const int c = int(std::lround((v.lambda + kVoteRange) / kVoteBin));
      const int half = std::min(int(std::ceil(2.5 * sigma / kVoteBin)), 50);
      const double inv = 1 / sigma;
      // exp(-x^2/2) along x_k = x_0 + k dx by two products a bin:
      // g_{k+1} = g_k r_k, r_{k+1} = r_k exp(-dx^2).
      const int b0 = std::max(0, c - half), b1 = std::min(kVoteBins - 1, c + half);
      const double x0 = (b0 * kVoteBin - kVoteRange - v.lambda) * inv, dx = kVoteBin * inv;
      double g = std::exp(-0.5 * x0 * x0), r = std::exp(-x0 * dx - 0.5 * dx * dx);
      const double q = std::exp(-dx * dx);
      for (int b = b0; b <= b1; ++b) {
        bins[size_t(b)] += float(v.weight * inv * g);
        g *= r, r *= q;
      }
    }
    const int best = int(std::max_element(bins.begin(), bins.end()) - bins.begin());
    int second = -1;
    const int clear = int(0.15 / kVoteBin);
    for (int b = 0; b < kVoteBins; ++b)
      if (std::abs(b - best) > clear && bins[size_t(b)] >= 0.5f * bins[size_t(best)] &&
          (second < 0 || bins[size_t(b)] > bins[size_t(second)]))
        second = b;
    for (int peak : {best, second}) {
      if (peak < 0) continue;
      // The weighted mean of the votes within 3 sigma of the peak.
      const double l0 = peak * kVoteBin - kVoteRange;
      double sw = 0, sl = 0;
      int support = 0;
      for (const auto& v : votes) {
        const double d = v.lambda - l0;
        if (d * d > 9 * v.sigma2) continue;
        sw += 1 / v.sigma2, sl += v.lambda / v.sigma2, ++support;
      }
      if (sw <= 0) continue;
      lambdas[n_lambda] = sl / sw, supports[n_lambda] = support, ++n_lambda;
    }
  }
  // A third value: the seeds' extents centred along the line. It is the
  // only evidence when the features that do correspond are all parallel to
  // the line (walls and floor seen along a corridor) while the lines of a
  // repeated structure agree on a wrong value: in one synthetic query 104
  // line votes (one vertical edge in five pieces, each a unit) and none
  // within 0.1 m of the truth. Added unless a vote peak is within 0.15 m.
  {
    auto centreAlong = [&](const PreparedSurface& s, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
      const Eigen::Vector3d mid = s.c + s.ex * 0.5 * (s.ext[0] + s.ext[1]) + s.ey * 0.5 * (s.ext[2] + s.ext[3]);
      return dir.dot(R * mid + t);
    };
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    const double centred = 0.5 * (centreAlong(ma, I, Eigen::Vector3d::Zero()) - centreAlong(qa, P.R, t0) +
                                  centreAlong(mb, I, Eigen::Vector3d::Zero()) - centreAlong(qb, P.R, t0));
    bool clear = true;
    for (int li = 0; li < n_lambda; ++li) clear = clear && std::abs(lambdas[li] - centred) >= 0.15;
    if (clear) lambdas[n_lambda] = centred, supports[n_lambda] = 0, ++n_lambda;
  }
  for (int li = 0; li < n_lambda && int(out->size()) < o.max_hypotheses; ++li) {
    P.t = t0 + lambdas[li] * dir;
    // A near-duplicate of an earlier hypothesis of this model adds nothing.
    bool dup = false;
    auto& mine = poses_of_model[size_t(mp.model)];
    for (const detail::Pose& e : mine)
      if ((e.t - P.t).squaredNorm() < 0.05 * 0.05 && (e.R.transpose() * P.R).trace() > kCos3DegTrace) {
        dup = true;
        break;
      }
    if (dup) continue;
    if (mine.empty()) models_with_poses.push_back(mp.model);
    mine.push_back(P);
    Hypothesis hyp;
    hyp.model = mp.model;
    hyp.T_model_query.linear() = P.R;
    hyp.T_model_query.translation() = P.t;
    hyp.seed_query[0] = qi, hyp.seed_query[1] = qk;
    hyp.seed_model[0] = ja, hyp.seed_model[1] = jb;
    hyp.last_dof_votes = supports[li];
    hyp.generated_rank = int(out->size());
    out->push_back(std::move(hyp));
  }
}

}  // namespace facet::recognition
