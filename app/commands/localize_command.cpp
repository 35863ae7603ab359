// facet localize --map MAP QUERY...: for each query image, the local model,
// the camera pose in the map, its posterior and the ranked hypotheses (with
// --json, every hypothesis's correspondences and per-feature terms).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/commands/cli_common.h"
#include "core/error.h"
#include "core/recognition/model_builder.h"
#include "core/recognition/recognizer.h"
#include "core/point_cloud.h"
#include "maps/gltf_export.h"
#include "maps/map_database.h"

namespace fs = std::filesystem;

namespace facet::cli {

namespace {

struct LocalizeArgs {
  std::string map;
  std::vector<std::string> queries;
  RecordingOptions rec;
  std::string calibration;
  std::string frames;
  int top = 5;
  bool json = false;
  bool any_camera = false;
  std::vector<double> gravity;
  std::string gltf;
  int gltf_rank = 1;
  ParamSet params;
};

nlohmann::json poseJson(const Eigen::Isometry3d& T) {
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m.push_back(T.matrix()(r, c));
  return m;
}

nlohmann::json matchesJson(const std::vector<recognition::FeatureMatch>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& m : v)
    a.push_back({{"query", m.query}, {"model", m.model}, {"llr", m.llr()}, {"direction_llr", m.direction_llr},
                 {"position_llr", m.position_llr}, {"direction_mahal2", m.direction_mahal2},
                 {"position_mahal2", m.position_mahal2}, {"similarity", m.similarity}});
  return a;
}

void runLocalize(const LocalizeArgs& a) {
  const recognition::Map map = maps::loadAnyMap(a.map);
  if (map.models.empty()) throw InputError(a.map, "the map has no local models (nothing to recognise)");
  // The map's build parameters (planes, lines, descriptors) process the
  // queries too, unless a flag says otherwise.
  ParamSet params = paramsOfMap(map, a.map);
  for (const auto& [name, value] : a.params.overrides()) params.set(name, value);
  recognition::RecognizerOptions ro = recognition::recognizerOptionsFromParams(params);
  recognition::Recognizer recognizer(map, ro);
  const Eigen::Vector3d gravity = parseDirection(a.gravity, "--gravity");  // zero: none
  nlohmann::json out = nlohmann::json::array();
  size_t known = 0, total = 0;
  for (const std::string& q : a.queries) {
    auto rec = openFromFlags(q, a.rec, a.calibration, params);
    if (!a.any_camera) checkSameCamera(map.camera, *rec, a.map);
    size_t first = 0, last = rec->size();
    if (!a.frames.empty()) parseRange(a.frames, rec->size(), &first, &last);
    auto processing = recognition::frameProcessorOptionsFromParams(params, map.descriptor.empty() ? "none" : map.descriptor);
    // The glTF scene draws the query's segments as their outlines (recognition
    // does not use them, so the answers are the same; ~1 ms more per frame).
    processing.map_extras = !a.gltf.empty();
    recognition::FrameProcessor proc(rec->calibration(), processing);
    for (size_t i = first; i < last; ++i) {
      const Frame f = rec->load(i);
      recognition::ProcessingTimes pt;
      recognition::LocalModel query = proc.process(f, &pt);
      query.gravity = gravity;
      const recognition::RecognitionResult r = recognizer.localize(query);
      if (!a.gltf.empty()) {
        fs::path out = a.gltf;
        if (last - first > 1 || a.queries.size() > 1)
          out = out.parent_path() / (out.stem().string() + "-" + f.info.name + out.extension().string());
        if (size_t(a.gltf_rank) > r.ranked.size()) {
          std::fprintf(stderr, "localize: %s has %zu hypotheses, no rank %d: no glTF written\n", f.info.name.c_str(),
                       r.ranked.size(), a.gltf_rank);
        } else {
          OrganizedCloud xyz;
          BackProjector(rec->calibration()).run(f.depth_raw, &xyz);
          const ColouredPoints cloud = framePoints(f, xyz, 4);
          exportLocalizationGltf(map, query, r, size_t(a.gltf_rank - 1), out, {}, &cloud);
          if (!a.json) std::printf("%s: hypothesis %d as glTF -> %s\n", f.info.name.c_str(), a.gltf_rank, out.c_str());
        }
      }
      ++total;
      known += r.known;
      if (a.json) {
        nlohmann::json j = {{"query", f.info.name},
                            {"source", rec->root().string()},
                            {"known", r.known},
                            {"decision", r.decision},
                            {"model", r.model},
                            {"model_name", r.model >= 0 ? map.models[size_t(r.model)].name : ""},
                            {"score", r.score},
                            {"posterior", r.posterior},
                            {"T_map_query", poseJson(r.T_map_query)},
                            {"T_model_query", poseJson(r.T_model_query)},
                            {"query_surfaces", query.surfaces.size()},
                            {"query_lines", query.lines.size()},
                            {"generated", r.generated},
                            {"candidates", r.candidates},
                            {"pruned_by_descriptor", r.pruned_by_descriptor},
                            {"absorbed", r.absorbed},
                            {"time_ms",
                             {{"back_projection", pt.back_projection_ms}, {"planes", pt.planes_ms},
                              {"lines", pt.lines_ms}, {"descriptors", pt.descriptors_ms},
                              {"generation", r.times.generation_ms}, {"evaluation", r.times.evaluation_ms},
                              {"refinement", r.times.refinement_ms}, {"localisation", r.times.total_ms}}}};
        nlohmann::json ranked = nlohmann::json::array();
        for (size_t k = 0; k < r.ranked.size() && int(k) < a.top; ++k) {
          const auto& h = r.ranked[k];
          ranked.push_back({{"rank", k + 1},
                            {"model", h.model},
                            {"model_name", map.models[size_t(h.model)].name},
                            {"score", h.score},
                            {"posterior", h.posterior},
                            {"in_place", h.in_place},
                            {"log_prior", h.log_prior},
                            {"T_model_query", poseJson(h.T_model_query)},
                            {"seed_query_surfaces", {h.seed_query[0], h.seed_query[1]}},
                            {"seed_model_surfaces", {h.seed_model[0], h.seed_model[1]}},
                            {"last_dof_votes", h.last_dof_votes},
                            {"generated_rank", h.generated_rank},
                            {"refined", h.refined},
                            {"surface_matches", matchesJson(h.surfaces)},
                            {"line_matches", matchesJson(h.lines)}});
        }
        j["ranked"] = ranked;
        out.push_back(j);
        continue;
      }
      const Eigen::Vector3d t = r.T_map_query.translation();
      const Eigen::Quaterniond qt(r.T_map_query.linear());
      std::printf("%s: %s\n", f.info.name.c_str(), r.decision.c_str());
      if (!r.ranked.empty())
        std::printf("  T_map_query: t = (%.3f, %.3f, %.3f) m, q (w x y z) = (%.4f, %.4f, %.4f, %.4f)\n", t.x(),
                    t.y(), t.z(), qt.w(), qt.x(), qt.y(), qt.z());
      std::printf("  %-4s %-22s %9s %9s %8s %6s %8s %6s\n", "rank", "local model", "score", "posterior", "surfaces",
                  "lines", "|t| (m)", "place");
      for (size_t k = 0; k < r.ranked.size() && int(k) < a.top; ++k) {
        const auto& h = r.ranked[k];
        // place: the pose is inside some local model's place ("out": its prior is exp(-place_margin_nats)).
        std::printf("  %-4zu %-22s %9.1f %9.4f %8zu %6zu %8.3f %6s\n", k + 1, map.models[size_t(h.model)].name.c_str(),
                    h.score, h.posterior, h.surfaces.size(), h.lines.size(), h.T_model_query.translation().norm(),
                    h.in_place ? "in" : "out");
      }
      std::printf("  %d hypotheses (%d pruned by descriptor, %d absorbed); processing %.1f ms, localisation %.1f ms\n",
                  r.generated, r.pruned_by_descriptor, r.absorbed, pt.total(), r.times.total_ms);
    }
  }
  if (a.json) std::cout << out.dump(2) << "\n";
  else std::printf("localize: %zu of %zu queries recognised\n", known, total);
}

}  // namespace

void addLocalizeCommand(CLI::App& app) {
  auto a = std::make_shared<LocalizeArgs>();
  auto* cmd = app.add_subcommand("localize", "Recognise the place and the camera pose of query RGB-D images in a map");
  cmd->add_option("--map,-m", a->map, "Map file (facet map build)")->required();
  cmd->add_option("queries", a->queries, "Query recordings or depth images")->required();
  addRecordingFlags(*cmd, a->rec, a->calibration, a->params);
  cmd->add_option("--frames", a->frames, "Frame range A:B of each query recording (default: all)");
  cmd->add_option("--top", a->top, "Hypotheses listed per query")->check(CLI::Range(1, 1000))->default_val(a->top);
  cmd->add_flag("--json", a->json, "Print JSON: the ranked hypotheses with every match's likelihood terms");
  cmd->add_flag("--any-camera", a->any_camera, "Accept queries from a camera other than the map's");
  cmd->add_option("--gravity", a->gravity,
                  "Gravity in the query camera's frame (X Y Z, e.g. from an IMU); restricts the orientation "
                  "against local models that know theirs")
      ->expected(3);
  cmd->add_option("--gltf", a->gltf,
                  "Write each result as a glTF 2.0 scene: the local model, the query's features placed by the "
                  "hypothesis, the matches (several frames: one file each, named after the frame)");
  cmd->add_option("--gltf-rank", a->gltf_rank, "--gltf: which hypothesis (1 = the best)")
      ->check(CLI::Range(1, 1000))
      ->default_val(a->gltf_rank);
  addParamFlags(*cmd, a->params, "recognition");
  addParamFlags(*cmd, a->params, "planes");
  addParamFlags(*cmd, a->params, "lines");
  addParamFlags(*cmd, a->params, "descriptors");
  cmd->callback([a] { setExitCode(runGuarded([&] { runLocalize(*a); })); });
}

}  // namespace facet::cli
