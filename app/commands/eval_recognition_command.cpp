// facet eval recognition: the place-recognition benchmark (method.md steps
// 6-9): the 7-Scenes protocol of ../shared/data/README.md and the four
// synthetic subsets of `facet synth bench` plus its unknown places. Prints
// the table of seed 000's comparison (subset, total, correct number and %),
// FCHI, hypotheses per query, stage times and the trade-off of positives
// correct vs unknowns rejected; writes OUT/recognition.md and per data set
// the queries' CSV, the trade-off CSV and an SVG curve.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "app/commands/cli_common.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/eval/recognition_eval.h"
#include "core/synth/dataset.h"
#include "maps/map_database.h"
#include "maps/recognition_report.h"

namespace fs = std::filesystem;

namespace facet::cli {

namespace {

struct EvalRecognitionArgs {
  std::string seven_scenes;
  std::string calibration;
  std::string synthetic;
  std::string out = "out/eval-recognition";
  std::string descriptor = "HSV16S";
  int threads = 2;
  bool gravity = false;
  std::string map;
  ParamSet params;
};

std::string defaultSevenScenes() {
  const char* env = std::getenv("FACET_DATA_DIR");
  return (fs::path(env ? env : FACET_DATA_DIR) / "7scenes-redkitchen-seq01").lexically_normal().string();
}

void runEvalRecognition(const EvalRecognitionArgs& a) {
  eval::RecognitionEvalOptions o;
  o.processing = recognition::frameProcessorOptionsFromParams(a.params, a.descriptor);
  o.recognizer = recognition::recognizerOptionsFromParams(a.params);
  o.threads = a.threads;
  o.gravity = a.gravity;
  o.map.threads = a.threads;
  fs::create_directories(a.out);
  std::string report = "# Place recognition (`facet eval recognition`)\n\n";
  std::vector<eval::RecognitionDataset> sets;
  auto progressFor = [](const std::string& label) {
    auto bar = std::make_shared<ProgressBar>(label);
    return [bar](const std::string&, size_t d, size_t t) { bar->update(d, t); };
  };
  const std::string seven = a.seven_scenes.empty() ? defaultSevenScenes() : a.seven_scenes;
  if (seven != "none" && fs::exists(seven)) {
    std::string calib = a.calibration;
    if (calib.empty()) calib = (fs::path(FACET_SOURCE_DIR) / "assets/calibration/7scenes-kinect.json").string();
    recognition::Map given;
    if (!a.map.empty()) {
      given = maps::loadAnyMap(a.map);
      if (given.models.empty()) throw InputError(a.map, "the map has no local models (nothing to recognise)");
      o.map_7scenes = &given;
      // The queries are processed as the map's images were.
      ParamSet p = paramsOfMap(given, a.map);
      for (const auto& [name, value] : a.params.overrides()) p.set(name, value);
      o.processing = recognition::frameProcessorOptionsFromParams(p, given.descriptor.empty() ? "none" : given.descriptor);
    }
    sets.push_back(eval::evaluateSevenScenes(seven, calib, o, progressFor("7-Scenes")));
    o.map_7scenes = nullptr;
    o.processing = recognition::frameProcessorOptionsFromParams(a.params, a.descriptor);
  } else if (seven != "none") {
    std::fprintf(stderr, "facet: skipping 7-Scenes: %s not found (pass --seven-scenes DIR, or none)\n", seven.c_str());
  }
  if (a.synthetic != "none") {
    fs::path dir = a.synthetic;
    if (dir.empty()) {
      dir = fs::path(a.out) / "synthetic";
      if (!fs::exists(dir / "manifest.json")) {
        ProgressBar bar("synthetic building");
        synth::BenchOptions bo;
        bo.size = "small";
        synth::writeBenchmark(dir, bo, [&](int d, int t, const std::string&) { bar.update(size_t(d), size_t(t)); });
      }
    }
    sets.push_back(eval::evaluateSynthetic(dir, o, progressFor("synthetic")));
  }
  if (sets.empty()) throw InputError(a.out, "nothing to evaluate: both data sets are none or missing");
  for (const auto& d : sets) {
    const std::string table = maps::recognitionTable(d, o.recognizer.min_score);
    std::cout << table << std::flush;
    report += table;
    for (const auto& f : maps::writeRecognitionFiles(d, o.recognizer.min_score, a.out))
      report += "- `" + f.filename().string() + "`\n";
    report += "\n";
  }
  writeFileAtomically(fs::path(a.out) / "recognition.md", report);
  std::printf("eval: wrote %s/recognition.md, the per-query CSVs and the trade-off curves (SVG)\n", a.out.c_str());
}

}  // namespace

void addEvalRecognitionCommand(CLI::App& eval) {
  auto a = std::make_shared<EvalRecognitionArgs>();
  auto* cmd = eval.add_subcommand("recognition",
                                  "Place recognition: the 7-Scenes protocol and the synthetic subsets; "
                                  "correct recognitions, FCHI, hypotheses, stage times, the unknown-place trade-off");
  cmd->add_option("--seven-scenes", a->seven_scenes,
                  "7-Scenes redkitchen seq-01 folder, or none (default: ../shared/data's)");
  cmd->add_option("--calibration", a->calibration,
                  "Calibration JSON for 7-Scenes (default: the project's assets/calibration/7scenes-kinect.json)");
  cmd->add_option("--synthetic", a->synthetic,
                  "A `facet synth bench` folder, or none (default: generate the small one in OUT/synthetic)");
  cmd->add_option("--out,-o", a->out, "Output folder")->default_val(a->out);
  cmd->add_option("--map", a->map,
                  "7-Scenes: recognise against this map (e.g. one that went through JSON or edits) instead of "
                  "building the protocol's keyframe map");
  cmd->add_option("--descriptor", a->descriptor, "Surface descriptor for pruning (a name, or none)")
      ->default_val(a->descriptor);
  cmd->add_option("--threads", a->threads, "Worker threads")->check(CLI::Range(1, 64))->default_val(a->threads);
  cmd->add_flag("--gravity", a->gravity,
                "Give the map and the queries the true gravity direction (as an IMU would; restricts the orientation)");
  addParamFlags(*cmd, a->params, "recognition");
  addParamFlags(*cmd, a->params, "planes");
  addParamFlags(*cmd, a->params, "lines");
  addParamFlags(*cmd, a->params, "descriptors");
  cmd->callback([a] { setExitCode(runGuarded([&] { runEvalRecognition(*a); })); });
}

}  // namespace facet::cli
