// Ground-truth checks and per-feature explanations of a pose (explain.h).
#include "core/recognition/explain.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/keyframes.h"
#include "core/recognition/recognizer_internal.h"

namespace facet::recognition {

namespace {

constexpr double kDeg = M_PI / 180.0;

std::string format(const char* fmt, double a = 0, double b = 0, double c = 0) {
  char text[240];
  std::snprintf(text, sizeof text, fmt, a, b, c);
  return text;
}

// Where a model point lands in the query's depth thumbnail (block units);
// false when behind the camera or outside the image.
bool inQueryView(const DepthThumbnail& D, const Eigen::Vector3d& p_query) {
  if (p_query.z() < 0.1) return false;
  const double u = D.fx * p_query.x() / p_query.z() + D.cx + 0.5, v = D.fy * p_query.y() / p_query.z() + D.cy + 0.5;
  return u >= 0 && v >= 0 && u < D.width && v < D.height;
}

// How far a pair got through the tests (higher: further), in the order
// scoring.cpp applies them: surfaces direction, offset, normal covariance,
// overlap; lines direction, overlap, direction covariance, position.
int stageOf(detail::PairGate g, bool line) {
  switch (g) {
    case detail::PairGate::kDirection: return 0;
    case detail::PairGate::kOffset: return 1;
    case detail::PairGate::kOverlap: return line ? 1 : 3;
    case detail::PairGate::kDirectionMahal: return 2;
    case detail::PairGate::kPosition: return 3;
    case detail::PairGate::kPass: return 4;
  }
  return 0;
}

FeatureFate fateOf(detail::PairGate g) {
  switch (g) {
    case detail::PairGate::kDirection: return FeatureFate::kDirection;
    case detail::PairGate::kOffset: return FeatureFate::kOffset;
    case detail::PairGate::kDirectionMahal: return FeatureFate::kDirectionMahal;
    case detail::PairGate::kOverlap: return FeatureFate::kOverlap;
    case detail::PairGate::kPosition: return FeatureFate::kPosition;
    case detail::PairGate::kPass: return FeatureFate::kNotPositive;
  }
  return FeatureFate::kDirection;
}

}  // namespace

double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDeg;
}

GroundTruthCheck checkGroundTruth(const Map& map, const RecognitionResult& result,
                                  const Eigen::Isometry3d& T_map_query_gt, const GroundTruthCriteria& c) {
  GroundTruthCheck g;
  double nearest = 1e30;
  for (size_t m = 0; m < map.models.size(); ++m) {
    const Eigen::Isometry3d& K = map.models[m].T_map_model;
    const double d = (K.translation() - T_map_query_gt.translation()).norm();
    const double axis = opticalAxisAngleDeg(K, T_map_query_gt);
    if (d > c.positive_m || axis > c.positive_deg) continue;
    g.right_models.push_back(int(m));
    if (d < nearest) nearest = d, g.expected_model = int(m), g.expected_distance_m = d, g.expected_angle_deg = axis;
  }
  auto isRight = [&](int m) { return std::find(g.right_models.begin(), g.right_models.end(), m) != g.right_models.end(); };
  for (size_t i = 0; i < result.ranked.size(); ++i) {
    const Hypothesis& h = result.ranked[i];
    const Eigen::Isometry3d T = map.models[size_t(h.model)].T_map_model * h.T_model_query;
    const double e_m = (T.translation() - T_map_query_gt.translation()).norm();
    const double e_deg = rotationErrorDeg(T, T_map_query_gt);
    if (i == 0) g.top_error_m = e_m, g.top_error_deg = e_deg;
    const bool ok = isRight(h.model) && e_m <= c.correct_m && e_deg <= c.correct_deg;
    g.correct.push_back(ok);
    if (ok && g.fchi == 0) g.fchi = int(i) + 1;
    if (h.model == g.expected_model && g.expected_rank == 0) g.expected_rank = int(i) + 1;
  }
  return g;
}

const char* featureFateName(FeatureFate f) {
  switch (f) {
    case FeatureFate::kMatched: return "matched";
    case FeatureFate::kIgnored: return "ignored (flagged)";
    case FeatureFate::kNotInView: return "not in view";
    case FeatureFate::kDirection: return "normal-angle gate";
    case FeatureFate::kOffset: return "offset gate";
    case FeatureFate::kDirectionMahal: return "normal covariance gate";
    case FeatureFate::kOverlap: return "no overlap";
    case FeatureFate::kPosition: return "position gate";
    case FeatureFate::kLowSimilarity: return "similarity < eps_s";
    case FeatureFate::kNotPositive: return "LLR <= 0";
    case FeatureFate::kTakenByOther: return "query feature taken";
  }
  return "?";
}

int PoseExplanation::matchedSurfaces() const {
  return int(std::count_if(surfaces.begin(), surfaces.end(),
                           [](const FeatureVerdict& v) { return v.fate == FeatureFate::kMatched; }));
}
int PoseExplanation::matchedLines() const {
  return int(std::count_if(lines.begin(), lines.end(),
                           [](const FeatureVerdict& v) { return v.fate == FeatureFate::kMatched; }));
}

PoseExplanation explainPose(const Map& map, int model, const LocalModel& query, const Eigen::Isometry3d& T_model_query,
                            const RecognizerOptions& o) {
  if (model < 0 || size_t(model) >= map.models.size())
    throw std::out_of_range("explainPose: no local model at index " + std::to_string(model));
  const LocalModel& M = map.models[size_t(model)];
  PoseExplanation ex;
  ex.model = model;
  ex.T_model_query = T_model_query;
  {
    Recognizer recognizer(map, o);
    ex.scored = recognizer.evaluatePose(query, model, T_model_query);
  }
  const Eigen::Matrix3d R = T_model_query.linear();
  const Eigen::Vector3d t = T_model_query.translation();
  const Eigen::Isometry3d T_query_model = T_model_query.inverse();
  const DepthThumbnail* view = query.depth.empty() ? nullptr : &query.depth;
  const detail::PreparedModel Q = detail::prepareModel(query);  // queries have no flagged features: same indices

  // Query features the assignment used, and for what.
  std::vector<int> query_surface_to(query.surfaces.size(), -1), query_line_to(query.lines.size(), -1);
  std::vector<const FeatureMatch*> surface_match(M.surfaces.size(), nullptr), line_match(M.lines.size(), nullptr);
  for (const FeatureMatch& m : ex.scored.surfaces) {
    if (m.query >= 0 && size_t(m.query) < query_surface_to.size()) query_surface_to[size_t(m.query)] = m.model;
    if (m.model >= 0 && size_t(m.model) < M.surfaces.size()) surface_match[size_t(m.model)] = &m;
  }
  for (const FeatureMatch& m : ex.scored.lines) {
    if (m.query >= 0 && size_t(m.query) < query_line_to.size()) query_line_to[size_t(m.query)] = m.model;
    if (m.model >= 0 && size_t(m.model) < M.lines.size()) line_match[size_t(m.model)] = &m;
  }

  for (size_t j = 0; j < M.surfaces.size(); ++j) {
    const ModelSurface& s = M.surfaces[j];
    FeatureVerdict v;
    v.model_feature = int(j);
    if (s.ignored) {
      v.fate = FeatureFate::kIgnored;
      v.why = "flagged by the operator; recognition skips it";
      ex.surfaces.push_back(v);
      continue;
    }
    if (const FeatureMatch* m = surface_match[j]) {
      v.fate = FeatureFate::kMatched, v.query = m->query, v.terms = *m, v.similarity = m->similarity;
      v.why = format("matched query S%.0f, LLR %.1f nats", m->query, m->llr());
      ex.surfaces.push_back(v);
      continue;
    }
    if (view) {
      const Eigen::Vector3d c_q = T_query_model * s.centroid_m, n_q = T_query_model.linear() * s.n;
      bool seen = false;
      for (const Eigen::Vector3f& p : s.samples_m) seen = seen || inQueryView(*view, T_query_model * p.cast<double>());
      if (s.samples_m.empty()) seen = inQueryView(*view, c_q);
      if (!seen || n_q.dot(c_q) > 0) {
        v.fate = FeatureFate::kNotInView;
        v.why = !seen ? (c_q.z() <= 0.1 ? "behind the query camera" : "projects outside the query image")
                      : "faces away from the query camera";
        ex.surfaces.push_back(v);
        continue;
      }
    }
    const detail::PreparedSurface ms = detail::prepareSurface(s);
    int best_stage = -1;
    double best_llr = -1e30, best_angle = 1e30;
    for (size_t i = 0; i < Q.surfaces.size(); ++i) {
      FeatureMatch fm;
      fm.query = int(i), fm.model = int(j);
      const detail::PairGate g = detail::surfacePairGate(o, Q.surfaces[i], ms, R, t, &fm);
      const double angle = std::acos(std::clamp((R * Q.surfaces[i].n).dot(ms.n), -1.0, 1.0)) / kDeg;
      best_angle = std::min(best_angle, angle);
      int stage = stageOf(g, false);
      float h = -1;
      if (g == detail::PairGate::kPass) {
        if (Q.surfaces[i].descriptor && ms.descriptor) h = descriptors::similarity(*Q.surfaces[i].descriptor, *ms.descriptor);
        fm.similarity = h;
        fm.descriptor_llr = float(detail::descriptorLlr(o, h));
        if (fm.llr() > 0) stage = 5;
      }
      const double llr = g == detail::PairGate::kPass ? fm.llr() : -fm.direction_mahal2 - fm.position_mahal2;
      if (stage > best_stage || (stage == best_stage && llr > best_llr)) {
        best_stage = stage, best_llr = llr;
        v.query = stage > 0 ? int(i) : -1;
        v.terms = fm, v.similarity = h;
        v.fate = stage == 5 ? FeatureFate::kTakenByOther : fateOf(g);
        if (g == detail::PairGate::kPass && stage == 4 && h >= 0 && h < o.eps_s) v.fate = FeatureFate::kLowSimilarity;
      }
    }
    switch (v.fate) {
      case FeatureFate::kDirection:
        v.why = Q.surfaces.empty() ? "the query has no surfaces"
                                   : format("nearest query normal is %.1f deg off (gate 15 deg)", best_angle);
        break;
      case FeatureFate::kOffset: v.why = format("query S%.0f is parallel but off the plane (offset gate, 99 %%)", v.query); break;
      case FeatureFate::kDirectionMahal:
        v.why = format("query S%.0f: normal Mahalanobis^2 %.1f > 9.21", v.query, v.terms.direction_mahal2);
        break;
      case FeatureFate::kOverlap:
        v.why = format("query S%.0f is on the plane, extents apart (margin %.2f m)", v.query,
                       o.overlap_margin_m);
        break;
      case FeatureFate::kLowSimilarity:
        v.why = format("query S%.0f fits, but similarity h %.2f < eps_s %.2f", v.query, v.similarity, o.eps_s);
        break;
      case FeatureFate::kNotPositive:
        v.why = format("query S%.0f fits, but the pair's LLR %.1f <= 0", v.query, v.terms.llr());
        break;
      case FeatureFate::kTakenByOther: {
        const int other = query_surface_to[size_t(v.query)];
        v.why = other >= 0 ? format("query S%.0f went to model S%.0f (a better pair)", v.query, other)
                           : format("query S%.0f (LLR %.1f) lost in the one-to-one assignment", v.query,
                                    v.terms.llr());
        break;
      }
      default: break;
    }
    ex.surfaces.push_back(v);
  }

  const detail::PreparedModel PM = detail::prepareModel(M);
  std::vector<int> prepared_line(M.lines.size(), -1);
  for (size_t k = 0; k < PM.line_index.size(); ++k) prepared_line[size_t(PM.line_index[k])] = int(k);
  for (size_t j = 0; j < M.lines.size(); ++j) {
    const ModelLine& l = M.lines[j];
    FeatureVerdict v;
    v.model_feature = int(j);
    if (l.ignored || prepared_line[j] < 0) {
      v.fate = FeatureFate::kIgnored;
      v.why = "flagged by the operator; recognition skips it";
      ex.lines.push_back(v);
      continue;
    }
    if (const FeatureMatch* m = line_match[j]) {
      v.fate = FeatureFate::kMatched, v.query = m->query, v.terms = *m;
      v.why = format("matched query L%.0f, LLR %.1f nats", m->query, m->llr());
      ex.lines.push_back(v);
      continue;
    }
    if (!o.use_lines) {
      v.fate = FeatureFate::kNotPositive;
      v.why = "lines are off (recognition.use_lines 0)";
      ex.lines.push_back(v);
      continue;
    }
    if (view && !inQueryView(*view, T_query_model * l.p0_m) && !inQueryView(*view, T_query_model * l.p1_m) &&
        !inQueryView(*view, T_query_model * (0.5 * (l.p0_m + l.p1_m)))) {
      v.fate = FeatureFate::kNotInView;
      v.why = "outside the query image or behind the camera";
      ex.lines.push_back(v);
      continue;
    }
    const detail::PreparedLine& ml = PM.lines[size_t(prepared_line[j])];
    int best_stage = -1;
    double best_llr = -1e30, best_angle = 1e30;
    for (size_t i = 0; i < Q.lines.size(); ++i) {
      FeatureMatch fm;
      fm.query = int(i), fm.model = int(j);
      const detail::PairGate g = detail::linePairGate(o, Q.lines[i], ml, R, t, &fm);
      best_angle = std::min(best_angle, std::acos(std::min(1.0, std::abs((R * Q.lines[i].u).dot(ml.u)))) / kDeg);
      int stage = stageOf(g, true);
      if (g == detail::PairGate::kPass && fm.llr() > 0) stage = 5;
      const double llr = g == detail::PairGate::kPass ? fm.llr() : -fm.direction_mahal2 - fm.position_mahal2;
      if (stage > best_stage || (stage == best_stage && llr > best_llr)) {
        best_stage = stage, best_llr = llr;
        v.query = stage > 0 ? int(i) : -1;
        v.terms = fm;
        v.fate = stage == 5 ? FeatureFate::kTakenByOther : fateOf(g);
      }
    }
    switch (v.fate) {
      case FeatureFate::kDirection:
        v.why = Q.lines.empty() ? "the query has no lines"
                                : format("nearest query line direction is %.1f deg off (gate 10 deg)", best_angle);
        break;
      case FeatureFate::kOverlap: v.why = format("query L%.0f is parallel but overlaps too little", v.query); break;
      case FeatureFate::kDirectionMahal:
        v.why = format("query L%.0f: direction Mahalanobis^2 %.1f > 9.21", v.query, v.terms.direction_mahal2);
        break;
      case FeatureFate::kPosition:
        v.why = format("query L%.0f: position Mahalanobis^2 %.1f > 9.21", v.query, v.terms.position_mahal2);
        break;
      case FeatureFate::kNotPositive: v.why = format("query L%.0f fits, but the pair's LLR %.1f <= 0", v.query, v.terms.llr()); break;
      case FeatureFate::kTakenByOther: {
        const int other = query_line_to[size_t(v.query)];
        v.why = other >= 0 ? format("query L%.0f went to model L%.0f (a better pair)", v.query, other)
                           : format("query L%.0f lost in the one-to-one assignment", v.query);
        break;
      }
      default: break;
    }
    ex.lines.push_back(v);
  }
  return ex;
}

std::vector<float> similarityMatrix(const LocalModel& query, const LocalModel& model) {
  std::vector<float> h(query.surfaces.size() * model.surfaces.size(), -1.f);
  for (size_t i = 0; i < query.surfaces.size(); ++i)
    for (size_t j = 0; j < model.surfaces.size(); ++j) {
      const auto& a = query.surfaces[i].descriptor;
      const auto& b = model.surfaces[j].descriptor;
      if (!a.empty() && !b.empty()) h[i * model.surfaces.size() + j] = descriptors::similarity(a, b);
    }
  return h;
}

}  // namespace facet::recognition
