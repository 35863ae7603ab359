#include "core/eval/recognition_eval.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/keyframes.h"
#include "core/parallel.h"
#include "core/recognition/explain.h"

namespace facet::eval {

using recognition::Map;

double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

namespace {

struct QueryJob {
  const Recording* rec = nullptr;
  int frame = 0;
  std::string subset;
  Eigen::Isometry3d T_world_query = Eigen::Isometry3d::Identity();
  bool positive = false;
  std::set<int> correct_models;  // local models that count as the right place
  Eigen::Vector3d gravity_world = Eigen::Vector3d::Zero();  // zero: none given
};

// Localises every job against `map` on options.threads threads.
std::vector<QueryOutcome> runQueries(const std::vector<QueryJob>& jobs, const Map& map,
                                     const RecognitionEvalOptions& o, const EvalProgress& progress) {
  std::vector<QueryOutcome> out(jobs.size());
  struct Worker {
    std::unique_ptr<recognition::FrameProcessor> proc;
    std::unique_ptr<recognition::Recognizer> rec;
  };
  std::vector<Worker> workers(size_t(std::max(1, o.threads)));
  recognition::RecognizerOptions ro = o.recognizer;
  ro.min_score = 0;  // the threshold is applied afterwards, for the whole sweep
  std::mutex mutex;
  size_t done = 0;
  parallelFor(jobs.size(), o.threads, [&](size_t k, int w) {
    const QueryJob& job = jobs[k];
    Worker& wk = workers[size_t(w)];
    if (!wk.proc) wk.proc = std::make_unique<recognition::FrameProcessor>(job.rec->calibration(), o.processing);
    if (!wk.rec) wk.rec = std::make_unique<recognition::Recognizer>(map, ro);
    const Frame f = job.rec->load(size_t(job.frame));
    QueryOutcome q;
    q.subset = job.subset;
    q.name = f.info.name;
    q.positive = job.positive;
    recognition::LocalModel query = wk.proc->process(f, &q.processing);
    if (!job.gravity_world.isZero()) query.gravity = job.T_world_query.linear().transpose() * job.gravity_world;
    const recognition::RecognitionResult r = wk.rec->localize(query);
    q.localisation = r.times;
    q.generated = r.generated;
    q.score = r.score;
    q.posterior = r.posterior;
    q.in_place = r.known;
    if (!r.ranked.empty()) {
      q.answer = map.models[size_t(r.model)].name;
      q.model_ok = job.correct_models.count(r.model) > 0;
      q.t_err_m = (r.T_map_query.translation() - job.T_world_query.translation()).norm();
      q.r_err_deg = rotationErrorDeg(r.T_map_query, job.T_world_query);
      q.pose_ok = q.t_err_m <= o.correct_m && q.r_err_deg <= o.correct_deg;
      for (size_t i = 0; i < r.ranked.size() && q.fchi == 0; ++i) {
        const auto& h = r.ranked[i];
        const Eigen::Isometry3d T = map.models[size_t(h.model)].T_map_model * h.T_model_query;
        if (job.correct_models.count(h.model) &&
            (T.translation() - job.T_world_query.translation()).norm() <= o.correct_m &&
            rotationErrorDeg(T, job.T_world_query) <= o.correct_deg)
          q.fchi = int(i) + 1;
      }
    }
    if (job.positive && !job.correct_models.empty()) {
      int nearest = -1;
      double best_d = 0;
      for (int m : job.correct_models) {
        const double d = (map.models[size_t(m)].T_map_model.translation() - job.T_world_query.translation()).norm();
        if (nearest < 0 || d < best_d) nearest = m, best_d = d;
      }
      const Eigen::Isometry3d T_model_query = map.models[size_t(nearest)].T_map_model.inverse() * job.T_world_query;
      q.truth_score = recognition::explainPose(map, nearest, query, T_model_query, ro).scored.score;
    }
    out[k] = std::move(q);
    if (progress) {
      std::lock_guard<std::mutex> lock(mutex);
      progress("localising queries", ++done, jobs.size());
    }
  });
  return out;
}

Map buildTimed(const Recording& rec, const RecognitionEvalOptions& o, const recognition::MapBuildOptions& mo,
               const EvalProgress& progress, double* seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  Map map = recognition::buildMap(rec, o.processing, mo, [&](size_t d, size_t n) {
    if (progress) progress("building the map", d, n);
  });
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return map;
}

}  // namespace

void computeTradeoff(RecognitionDataset* d) {
  std::vector<double> thresholds = {0};
  for (const auto& q : d->queries)
    if (q.in_place) thresholds.push_back(q.score + 1e-9);
  std::sort(thresholds.begin(), thresholds.end());
  thresholds.erase(std::unique(thresholds.begin(), thresholds.end()), thresholds.end());
  size_t npos = 0, nunk = 0;
  for (const auto& q : d->queries) (q.positive ? npos : nunk)++;
  d->tradeoff.clear();
  d->balanced = {};
  double best = -1;
  for (double th : thresholds) {
    size_t pc = 0, ur = 0;
    for (const auto& q : d->queries)
      if (q.correctAt(th)) (q.positive ? pc : ur)++;
    TradeoffPoint p;
    p.min_score = th;
    p.positives_correct = npos ? double(pc) / npos : 0;
    p.unknowns_rejected = nunk ? double(ur) / nunk : 1;
    d->tradeoff.push_back(p);
    const double m = std::min(p.positives_correct, p.unknowns_rejected);
    if (m > best + 1e-12) best = m, d->balanced = p;
  }
}

RecognitionDataset evaluateSevenScenes(const std::filesystem::path& dir, const std::filesystem::path& calibration,
                                       const RecognitionEvalOptions& o, const EvalProgress& progress) {
  RecordingOptions ro;
  ro.format = "7scenes";
  if (!calibration.empty()) ro.calibration_file = calibration;
  const auto rec = openRecording(dir, ro);
  if (rec->size() < 1000)
    throw InputError(dir, "the 7-Scenes protocol needs frames 0-999, the recording has " +
                              std::to_string(rec->size()));
  RecognitionDataset d;
  d.name = "7-Scenes redkitchen";
  d.source = dir.string();
  recognition::MapBuildOptions mo = o.map;
  mo.selection = "keyframes";
  mo.first = 0, mo.last = 499;
  mo.fuse_radius_m = 0;  // a hand-held take: every keyframe is its own viewpoint
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  if (o.gravity) {
    const auto file = dir / "gravity-direction.txt";
    std::ifstream gin(file);
    if (!(gin >> g.x() >> g.y() >> g.z()) || !g.allFinite() || g.norm() < 1e-6)
      throw InputError(file, "expected three numbers, the direction of gravity in the world frame");
    g.normalize();
    mo.gravity_world = g;
  }
  Map built;
  if (o.map_7scenes) {
    const PinholeIntrinsics& a = o.map_7scenes->camera;
    const PinholeIntrinsics& b = rec->calibration().depth;
    if (a.width != b.width || a.height != b.height || std::abs(a.fx - b.fx) > 0.01 * a.fx)
      throw InputError(dir, "the given map was built with another camera than this recording's");
    d.map_frames = 0;
    for (const auto& m : o.map_7scenes->models) d.map_frames += int(m.source_frames.size());
  } else {
    d.map_frames = int(recognition::selectMapFrames(*rec, mo).size());
    built = buildTimed(*rec, o, mo, progress, &d.map_build_s);
  }
  const Map& map = o.map_7scenes ? *o.map_7scenes : built;
  d.map_models = int(map.models.size());
  std::vector<QueryJob> jobs;
  for (int f = 500; f <= 995; f += 5) {
    QueryJob j;
    j.rec = rec.get();
    j.frame = f;
    const auto& T = rec->info(size_t(f)).T_world_camera;
    if (!T) throw InputError(dir, "query frame " + std::to_string(f) + " has no ground-truth pose");
    j.T_world_query = *T;
    for (size_t m = 0; m < map.models.size(); ++m) {
      const Eigen::Isometry3d& K = map.models[m].T_map_model;
      if ((K.translation() - T->translation()).norm() <= o.positive_m && opticalAxisAngleDeg(K, *T) <= o.positive_deg)
        j.correct_models.insert(int(m));
    }
    j.positive = !j.correct_models.empty();
    j.subset = j.positive ? "positive" : "unknown";
    j.gravity_world = g;
    jobs.push_back(std::move(j));
  }
  d.subsets = {"positive", "unknown"};
  d.queries = runQueries(jobs, map, o, progress);
  computeTradeoff(&d);
  return d;
}

namespace {

// frames.txt of a synthetic recording: frame index -> place id.
std::map<int, int> readPlaces(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot be read (the place of every map frame is needed)");
  std::map<int, int> places;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double t;
    int frame, place;
    if (!(s >> t >> frame >> place))
      throw InputError(file.string() + ":" + std::to_string(line_no), "expected 'timestamp frame place ...'");
    places[frame] = place;
  }
  return places;
}

}  // namespace

RecognitionDataset evaluateSynthetic(const std::filesystem::path& dir, const RecognitionEvalOptions& o,
                                     const EvalProgress& progress) {
  const auto manifest_path = dir / "manifest.json";
  std::ifstream in(manifest_path);
  if (!in) throw InputError(manifest_path, "cannot be read (write the benchmark with `facet synth bench`)");
  nlohmann::json manifest;
  try {
    in >> manifest;
  } catch (const std::exception& e) {
    throw InputError(manifest_path, std::string("is not valid JSON: ") + e.what());
  }
  RecognitionDataset d;
  d.name = "synthetic";
  d.source = dir.string();
  const auto map_rec = openRecording(dir / "map");
  const auto places = readPlaces(dir / "map" / "frames.txt");
  recognition::MapBuildOptions mo = o.map;
  const Eigen::Vector3d g = o.gravity ? Eigen::Vector3d(0, 0, -1) : Eigen::Vector3d::Zero();  // world z is up
  mo.gravity_world = g;
  const auto groups = recognition::selectMapFrames(*map_rec, mo);
  Map map = buildTimed(*map_rec, o, mo, progress, &d.map_build_s);
  d.map_models = int(map.models.size());
  d.map_frames = 0;
  std::map<int, std::set<int>> models_of_place;
  for (size_t m = 0; m < groups.size(); ++m) {
    d.map_frames += int(groups[m].size());
    const int frame = groups[m].front();
    auto it = places.find(frame);
    if (it == places.end())
      throw InputError(dir / "map" / "frames.txt", "has no place for map frame " + std::to_string(frame));
    models_of_place[it->second].insert(int(m));
  }
  std::map<std::string, std::unique_ptr<Recording>> recs;
  std::vector<QueryJob> jobs;
  try {
    for (const auto& q : manifest.at("queries")) {
      const std::string recording = q.at("recording").get<std::string>();
      auto& rec = recs[recording];
      if (!rec) rec = openRecording(dir / recording);
      QueryJob j;
      j.rec = rec.get();
      j.frame = q.at("frame").get<int>();
      j.subset = q.at("subset").get<std::string>();
      if (j.frame < 0 || j.frame >= int(rec->size()))
        throw InputError(manifest_path, "query frame " + std::to_string(j.frame) + " is not in " + recording);
      const auto& T = rec->info(size_t(j.frame)).T_world_camera;
      if (!T) throw InputError(dir / recording, "frame " + std::to_string(j.frame) + " has no ground-truth pose");
      j.T_world_query = *T;
      j.gravity_world = g;
      const int place = q.at("map_place").get<int>();
      j.positive = place >= 0;
      if (j.positive) {
        // Its place, and (as the 7-Scenes protocol) any local model with an
        // image within the positive radius of it: places of a room can be near.
        j.correct_models = models_of_place[place];
        for (size_t m = 0; m < map.models.size(); ++m)
          for (const auto& T_src : map.models[m].T_model_source) {
            const Eigen::Isometry3d K = map.models[m].T_map_model * T_src;
            if ((K.translation() - T->translation()).norm() <= o.positive_m &&
                opticalAxisAngleDeg(K, *T) <= o.positive_deg)
              j.correct_models.insert(int(m));
          }
      }
      jobs.push_back(std::move(j));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(manifest_path, std::string("unexpected layout: ") + e.what());
  }
  for (const char* s : {"unchanged", "dynamic", "lighting", "both", "unknown"})
    for (const auto& j : jobs)
      if (j.subset == s) {
        d.subsets.push_back(s);
        break;
      }
  d.queries = runQueries(jobs, map, o, progress);
  computeTradeoff(&d);
  return d;
}

}  // namespace facet::eval
