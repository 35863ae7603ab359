// facet synth bench --out DIR: the synthetic place-recognition benchmark
// (map + four query subsets + unknown places) with full ground truth.
#include <iostream>
#include <map>

#include "app/commands/cli_common.h"
#include "core/error.h"
#include "core/synth/dataset.h"

namespace facet::cli {

namespace {

struct SynthArgs {
  std::string out;
  std::string size = "small";
  uint64_t seed = 1;
  int threads = 2;
  ParamSet params;
};

synth::SensorModel sensorFromParams(const ParamSet& p) {
  synth::SensorModel s;
  s.K.fx = s.K.fy = p.get("synth.focal_px");
  s.min_depth_m = float(p.get("synth.min_depth_m"));
  s.max_depth_m = float(p.get("synth.max_depth_m"));
  if (s.min_depth_m >= s.max_depth_m) throw std::invalid_argument("synth.min_depth_m must be below synth.max_depth_m");
  s.disparity_sigma_px = float(p.get("synth.disparity_sigma_px"));
  s.disparity_step_px = float(p.get("synth.disparity_step_px"));
  s.edge_dropout = float(p.get("synth.edge_dropout"));
  s.flying_pixel = float(p.get("synth.flying_pixel"));
  s.read_noise = float(p.get("synth.read_noise"));
  return s;
}

void runBench(const SynthArgs& a) {
  synth::BenchOptions o;
  o.size = a.size, o.seed = a.seed, o.threads = a.threads;
  o.queries_per_place = a.params.getInt("synth.queries_per_place");
  o.sensor = sensorFromParams(a.params);
  ProgressBar bar("synth");
  const synth::BenchSummary s =
      synth::writeBenchmark(a.out, o, [&](int done, int total, const std::string&) { bar.update(size_t(done), size_t(total)); });
  std::map<std::string, int> per_subset;
  for (const auto& q : s.queries) ++per_subset[q.subset];
  std::cout << "facet synth: wrote " << a.out << " in " << s.seconds << " s\n"
            << "  map       " << s.map_frames << " frames at " << s.map_places << " places (of " << s.places << ")\n";
  for (const char* k : {"unchanged", "dynamic", "lighting", "both", "unknown"})
    std::cout << "  " << k << std::string(10 - std::string(k).size(), ' ') << per_subset[k] << " queries\n";
  std::cout << "  manifest  " << a.out << "/manifest.json, contact sheet " << a.out << "/contact_sheet.png\n";
}

}  // namespace

void addSynthCommand(CLI::App& app) {
  auto* synth = app.add_subcommand("synth", "Synthetic RGB-D buildings with ground truth");
  synth->require_subcommand(1);
  auto a = std::make_shared<SynthArgs>();
  auto* bench = synth->add_subcommand("bench", "Write the place-recognition benchmark: a map recording, query "
                                               "recordings in four subsets (unchanged, dynamic, lighting, both) "
                                               "and unknown places, in TUM RGB-D layout with ground truth");
  bench->add_option("--out,-o", a->out, "Output folder (generated files in it are replaced)")->required();
  bench->add_option("--seed", a->seed, "Building and noise seed: the same seed gives bit-identical files")->default_val(1);
  bench->add_option("--size", a->size, "small (the demo and tests, seconds) or bench (~1000 queries)")
      ->check(CLI::IsMember({"small", "bench"}))->default_val("small");
  bench->add_option("--threads", a->threads, "Render threads (results do not depend on it)")->check(CLI::Range(1, 64))->default_val(2);
  addParamFlags(*bench, a->params, "synth");
  bench->callback([a] { setExitCode(runGuarded([&] { runBench(*a); })); });
}

}  // namespace facet::cli
