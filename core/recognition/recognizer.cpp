#include "core/recognition/recognizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/recognition/model_builder.h"
#include "core/recognition/recognizer_internal.h"

namespace facet::recognition {

namespace {

constexpr double kDeg = M_PI / 180.0;

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double rotationDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() / kDeg; }

}  // namespace

void RecognizerOptions::check() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("recognition: ") + what);
  };
  need(seed_surfaces >= 2, "seed_surfaces must be at least 2");
  need(min_pair_angle_deg > 0 && min_pair_angle_deg < 90, "min_pair_angle_deg must be in (0, 90)");
  need(eps_s >= 0 && eps_s <= 1, "eps_s must be in [0, 1]");
  need(max_hypotheses >= 1 && hypotheses_per_model >= 1, "max_hypotheses and hypotheses_per_model must be at least 1");
  need(normal_floor_deg >= 0 && offset_floor_m >= 0, "floors must not be negative");
  need(offset_range_m > 0 && line_range_m > 0, "ranges must be positive");
  need(keep_top >= 1 && refine_top >= 0, "keep_top must be at least 1");
  need(place_slack_m >= 0 && place_slack_m <= 1, "place_slack_m must be in [0, 1]");
  need(place_margin_nats >= 0 && seed_levels_per_nat >= 0 && seed_levels_per_nat <= 10,
       "place_margin_nats must not be negative and seed_levels_per_nat must be in [0, 10]");
}

RecognizerOptions recognizerOptionsFromParams(const ParamSet& p) {
  RecognizerOptions o;
  o.seed_surfaces = p.getInt("recognition.seed_surfaces");
  o.min_pair_angle_deg = p.get("recognition.min_pair_angle_deg");
  o.eps_s = p.get("recognition.eps_s");
  o.max_hypotheses = p.getInt("recognition.max_hypotheses");
  o.hypotheses_per_model = p.getInt("recognition.hypotheses_per_model");
  o.normal_floor_deg = p.get("recognition.normal_floor_deg");
  o.offset_floor_m = p.get("recognition.offset_floor_m");
  o.offset_range_m = p.get("recognition.offset_range_m");
  o.overlap_margin_m = p.get("recognition.overlap_margin_m");
  o.use_lines = p.getInt("recognition.use_lines") != 0;
  o.line_weight = p.get("recognition.line_weight");
  o.free_space_nats = p.get("recognition.free_space_nats");
  o.descriptor_weight = p.get("recognition.descriptor_weight");
  o.neighbour_radius_m = p.get("recognition.neighbour_radius_m");
  o.gravity_tolerance_deg = p.get("recognition.gravity_tolerance_deg");
  o.refine_top = p.getInt("recognition.refine_top");
  o.full_evaluations = p.getInt("recognition.full_evaluations");
  o.min_score = p.get("recognition.min_score");
  o.place_radius_m = p.get("recognition.place_radius_m");
  o.place_angle_deg = p.get("recognition.place_angle_deg");
  o.place_slack_m = p.get("recognition.place_slack_m");
  o.place_margin_nats = p.get("recognition.place_margin_nats");
  o.seed_levels_per_nat = p.get("recognition.seed_levels_per_nat");
  o.check();
  return o;
}

namespace detail {

PreparedSurface prepareSurface(const ModelSurface& s) {
  PreparedSurface q;
  q.n = s.n, q.c = s.centroid_m, q.rho = s.rho_m;
  q.ex = s.R_model_surface.col(0), q.ey = s.R_model_surface.col(1);
  q.Rt = s.R_model_surface.transpose();
  q.cov = s.cov_s1_s2_rho;
  q.cov_n = s.cov_s1_s2_rho.topLeftCorner<2, 2>();
  q.ext = s.extent_m;
  q.descriptor = s.descriptor.empty() ? nullptr : &s.descriptor;
  q.samples = &s.samples_m;
  q.var_centroid = q.varianceAt(q.c);
  return q;
}

PreparedModel prepareModel(const LocalModel& m) {
  PreparedModel p;
  p.surfaces.reserve(m.surfaces.size());
  for (size_t k = 0; k < m.surfaces.size(); ++k) {
    const ModelSurface& s = m.surfaces[k];
    if (s.ignored) continue;  // flagged by the operator (a person, a moved chair)
    p.surface_index.push_back(int(k));
    p.surfaces.push_back(prepareSurface(s));
    const PreparedSurface& q = p.surfaces.back();
    p.planes.push_back({q.n.x(), q.n.y(), q.n.z(), q.rho, q.var_centroid});
  }
  p.own = p.surfaces.size();
  p.lines.reserve(m.lines.size());
  for (size_t k = 0; k < m.lines.size(); ++k) {
    const ModelLine& l = m.lines[k];
    if (l.ignored) continue;
    p.line_index.push_back(int(k));
    PreparedLine q;
    q.p0 = l.p0_m, q.p1 = l.p1_m, q.u = l.direction.normalized(), q.mid = 0.5 * (l.p0_m + l.p1_m);
    q.length = l.length_m;
    const Eigen::Vector3d a = std::abs(q.u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    q.B.col(0) = q.u.cross(a).normalized();
    q.B.col(1) = q.u.cross(q.B.col(0));
    q.cov_mid = 0.25 * (l.cov_p0_m2 + l.cov_p1_m2);
    const double L2 = std::max(q.length * q.length, 1e-4);
    q.cov_dir = (l.cov_p0_m2 + l.cov_p1_m2) / L2;
    p.lines.push_back(q);
  }
  return p;
}

}  // namespace detail

Recognizer::Recognizer(const Map& map, const RecognizerOptions& options)
    : map_(map), opt_(options), impl_(std::make_unique<Impl>()) {
  opt_.check();
  if (map.models.empty()) throw InputError(map.source, "the map has no local models");
  impl_->models.reserve(map.models.size());
  impl_->T_source_map.resize(map.models.size());
  for (size_t k = 0; k < map.models.size(); ++k) {
    const LocalModel& m = map.models[k];
    impl_->models.push_back(detail::prepareModel(m));
    impl_->models.back().gravity = m.gravity;
    // The place test's frames, once: every image of the model (its own frame without any).
    const Eigen::Isometry3d T_model_map = m.T_map_model.inverse();
    if (m.T_model_source.empty()) impl_->T_source_map[k].push_back(T_model_map);
    for (const auto& T_model_source : m.T_model_source)
      impl_->T_source_map[k].push_back(T_model_source.inverse() * T_model_map);
  }
  if (map.poses_known && opt_.neighbour_radius_m > 0) impl_->addNeighbours(map, opt_.neighbour_radius_m);
  impl_->similarity.resize(map.models.size());
  const int ns = opt_.seed_surfaces;
  impl_->pairs_by_rank.assign(size_t(2 * ns), {});
  const double min_angle = opt_.min_pair_angle_deg * kDeg;
  for (size_t k = 0; k < impl_->models.size(); ++k) {
    const auto& s = impl_->models[k].surfaces;
    const int n = std::min<int>(int(s.size()), ns);
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) {
        const double angle = std::acos(std::clamp(s[a].n.dot(s[b].n), -1.0, 1.0));
        if (angle < min_angle || angle > M_PI - min_angle) continue;
        const double sigma =
            std::sqrt(s[a].cov_n(0, 0) + s[a].cov_n(1, 1) + s[b].cov_n(0, 0) + s[b].cov_n(1, 1));
        impl_->pairs_by_rank[size_t(a + b)].push_back({int(k), a, b, float(angle), float(sigma)});
      }
  }
  for (auto& g : impl_->pairs_by_rank)
    std::sort(g.begin(), g.end(), [](const detail::SeedPair& x, const detail::SeedPair& y) {
      return x.angle_rad < y.angle_rad;
    });
}

Recognizer::~Recognizer() = default;

void Recognizer::Impl::addNeighbours(const Map& map, double radius_m) {
  neighbour_surfaces.resize(map.models.size());
  const double cos5 = std::cos(5 * kDeg);
  for (size_t m = 0; m < map.models.size(); ++m) {
    auto store = std::make_unique<std::vector<ModelSurface>>();
    std::vector<std::pair<int, int>> from;
    const Eigen::Isometry3d T_map_m = map.models[m].T_map_model;
    for (size_t k = 0; k < map.models.size(); ++k) {
      if (k == m || (map.models[k].T_map_model.translation() - T_map_m.translation()).norm() > radius_m) continue;
      const Eigen::Isometry3d T_m_k = T_map_m.inverse() * map.models[k].T_map_model;
      const auto& own = models[m].surfaces;
      for (size_t j = 0; j < map.models[k].surfaces.size(); ++j) {
        if (map.models[k].surfaces[j].ignored) continue;
        ModelSurface s = transformSurface(map.models[k].surfaces[j], T_m_k);
        // Already in the local model itself: same plane, overlapping.
        bool known = false;
        for (size_t o = 0; o < models[m].own && !known; ++o)
          known = own[o].n.dot(s.n) > cos5 && std::abs(own[o].n.dot(s.centroid_m) - own[o].rho) < 0.05 &&
                  std::abs(s.n.dot(own[o].c) - s.rho_m) < 0.05;
        if (known) continue;
        store->push_back(std::move(s));
        from.push_back({int(k), int(j)});
      }
    }
    neighbour_surfaces[m] = std::move(store);
    auto& P = models[m];
    for (size_t e = 0; e < neighbour_surfaces[m]->size(); ++e) {
      const detail::PreparedSurface q = detail::prepareSurface((*neighbour_surfaces[m])[e]);
      P.surfaces.push_back(q);
      P.planes.push_back({q.n.x(), q.n.y(), q.n.z(), q.rho, q.var_centroid});
      P.neighbour_of.push_back(from[e]);
    }
  }
}

namespace {

// A hypothesis's model feature indices from the prepared model's (flagged
// features left out, neighbours' surfaces appended) to the local model's own.
void toModelIndices(const detail::PreparedModel& P, int total, Hypothesis* h) {
  auto surface = [&](int j) {
    if (j < 0) return j;
    return size_t(j) < P.own ? P.surface_index[size_t(j)] : total + (j - int(P.own));  // a neighbour's
  };
  for (int& j : h->seed_model) j = surface(j);
  for (auto& m : h->surfaces) m.model = surface(m.model);
  for (auto& m : h->lines) m.model = m.model >= 0 ? P.line_index[size_t(m.model)] : m.model;
  for (int& j : h->contradicted) j = surface(j);
}

}  // namespace

Hypothesis Recognizer::evaluatePose(const LocalModel& query, int model, const Eigen::Isometry3d& T_model_query) {
  if (model < 0 || size_t(model) >= map_.models.size())
    throw std::out_of_range("evaluatePose: no local model at index " + std::to_string(model));
  Impl& I = *impl_;
  I.setQuery(query);
  Hypothesis h;
  h.model = model;
  h.T_model_query = T_model_query;
  I.evaluate(opt_, &h, true);
  toModelIndices(I.models[size_t(model)], int(map_.models[size_t(model)].surfaces.size()), &h);
  return h;
}

RecognitionResult Recognizer::localize(const LocalModel& query) {
  RecognitionResult res;
  const auto t_all = std::chrono::steady_clock::now();
  Impl& I = *impl_;
  I.setQuery(query);

  auto t0 = std::chrono::steady_clock::now();
  std::vector<Hypothesis> hyps;
  I.generate(opt_, &hyps, &res);
  res.generated = int(hyps.size());
  res.times.generation_ms = msSince(t0);

  t0 = std::chrono::steady_clock::now();
  // Surfaces first for all, then lines and free space for the best of them.
  auto byScore = [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; };
  for (auto& h : hyps) I.evaluate(opt_, &h, false);
  std::sort(hyps.begin(), hyps.end(), byScore);
  const size_t full = std::min(hyps.size(), size_t(opt_.full_evaluations));
  for (size_t k = 0; k < full; ++k) I.evaluate(opt_, &hyps[k], true);
  hyps.resize(full);
  std::sort(hyps.begin(), hyps.end(), byScore);
  res.times.evaluation_ms = msSince(t0);

  t0 = std::chrono::steady_clock::now();
  // Refine the best distinct ones (a duplicate of a refined one would refine to it).
  int refined = 0;
  for (size_t k = 0; k < hyps.size() && refined < opt_.refine_top; ++k) {
    I.refine(opt_, &hyps[k]);
    ++refined;
  }
  std::sort(hyps.begin(), hyps.end(), [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  res.times.refinement_ms = msSince(t0);

  // Representatives: a hypothesis whose map pose is within duplicate_m /
  // duplicate_deg of a better one (of any local model) is absorbed by it.
  std::vector<Hypothesis> reps;
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> rep_pose;
  for (auto& h : hyps) {
    const Eigen::Isometry3d T = map_.models[size_t(h.model)].T_map_model * h.T_model_query;
    bool absorbed = false;
    for (const auto& P : rep_pose)
      if ((P.translation() - T.translation()).norm() < opt_.duplicate_m &&
          rotationDeg(P.linear().transpose() * T.linear()) < opt_.duplicate_deg) {
        absorbed = true;
        break;
      }
    if (absorbed) {
      ++res.absorbed;
      continue;
    }
    rep_pose.push_back(T);
    reps.push_back(std::move(h));
  }
  // The place test of a pose against local model k: how far inside the
  // place of its nearest image the pose lies, max(d / radius, axis / angle)
  // (below 1: inside; up to 1 + slack / radius: inside within the estimate's
  // error), -1 when outside every image's place.
  const double slack_m = opt_.place_radius_m > 0 ? opt_.place_slack_m : 0;
  auto placeDepth = [&](size_t k, const Eigen::Isometry3d& T_map_query) {
    double best = -1;
    for (const Eigen::Isometry3d& T_source_map : I.T_source_map[k]) {
      const Eigen::Isometry3d T_src_query = T_source_map * T_map_query;
      const double d = T_src_query.translation().norm();
      const double axis = std::acos(std::clamp(T_src_query.linear()(2, 2), -1.0, 1.0)) / kDeg;
      if (opt_.place_radius_m > 0 && d > opt_.place_radius_m + slack_m) continue;
      if (opt_.place_angle_deg > 0 && axis > opt_.place_angle_deg) continue;
      const double depth = std::max(opt_.place_radius_m > 0 ? d / opt_.place_radius_m : 0.0,
                                    opt_.place_angle_deg > 0 ? axis / opt_.place_angle_deg : 0.0);
      if (best < 0 || depth < best) best = depth;
    }
    return best;
  };
  // The place of a pose: its hypothesis's local model when the pose is
  // inside that model's place (not only within the slack); else (maps with
  // poses) the local model whose place it lies deepest inside: a pose in
  // the slack of one place and inside another belongs to the other; -1: none.
  auto placeOf = [&](const Hypothesis& h) {
    const Eigen::Isometry3d T = map_.models[size_t(h.model)].T_map_model * h.T_model_query;
    const double own = placeDepth(size_t(h.model), T);
    int place = own >= 0 ? h.model : -1;
    if ((own < 0 || own > 1) && map_.poses_known) {
      double place_depth = own >= 0 ? own : 1e30;
      for (size_t k = 0; k < map_.models.size(); ++k) {
        const double depth = placeDepth(k, T);
        if (depth >= 0 && depth < place_depth) place_depth = depth, place = int(k);
      }
    }
    return place;
  };
  // The posterior: a pose outside every place has prior weight
  // exp(-place_margin_nats) against one inside. A query from a mapped place
  // is inside one, so a better-scoring pose outside (a repeated corridor bay
  // seen from a model of the next bay, a symmetric room turned round) must
  // beat the best inside by that margin to be the answer, which then is
  // "unknown place". Ranked by score + log prior.
  for (auto& h : reps) {
    h.in_place = placeOf(h) >= 0;
    h.log_prior = h.in_place ? 0.0 : -opt_.place_margin_nats;
  }
  std::stable_sort(reps.begin(), reps.end(), [](const Hypothesis& a, const Hypothesis& b) {
    return a.score + a.log_prior > b.score + b.log_prior;
  });
  if (!reps.empty()) {
    const double smax = reps.front().score + reps.front().log_prior;
    double z = 0;
    for (const auto& h : reps) z += std::exp(h.score + h.log_prior - smax);
    for (auto& h : reps) h.posterior = std::exp(h.score + h.log_prior - smax) / z;
  }
  if (int(reps.size()) > opt_.keep_top) reps.resize(size_t(opt_.keep_top));
  // Indices of the prepared (unflagged) features back to the local models' own.
  for (auto& h : reps) toModelIndices(I.models[size_t(h.model)], int(map_.models[size_t(h.model)].surfaces.size()), &h);
  res.ranked = std::move(reps);

  std::ostringstream why;
  if (res.ranked.empty()) {
    res.known = false;
    why << "no hypothesis: no pair of non-parallel surfaces matched any local model";
  } else {
    const Hypothesis& best = res.ranked.front();
    res.model = best.model;
    res.T_model_query = best.T_model_query;
    res.T_map_query = map_.models[size_t(best.model)].T_map_model * best.T_model_query;
    res.score = best.score;
    res.posterior = best.posterior;
    const int place = placeOf(best);
    if (best.score < opt_.min_score) {
      why << "unknown place: best score " << best.score << " nats is below recognition.min_score = "
          << opt_.min_score;
    } else if (place < 0) {
      why << "unknown place: the best pose is outside every local model's place (farther than "
          << opt_.place_radius_m + slack_m << " m or turned more than " << opt_.place_angle_deg << " deg from all images)";
    } else {
      res.known = true;
      if (place != best.model) {
        res.model = place;
        res.T_model_query = map_.models[size_t(place)].T_map_model.inverse() * res.T_map_query;
      }
      why << "recognised: local model " << map_.models[size_t(res.model)].name << ", score " << best.score
          << " nats, posterior " << best.posterior;
    }
  }
  res.decision = why.str();
  res.times.total_ms = msSince(t_all);
  return res;
}

}  // namespace facet::recognition
