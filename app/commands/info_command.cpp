// facet info DIR: what a recording holds (format, frames, sizes, intrinsics,
// depth range, ground truth) in words or as JSON.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands/cli_common.h"
#include "core/recording_stats.h"

namespace facet::cli {

namespace {

struct InfoArgs {
  std::string path;
  RecordingOptions rec;
  std::string calibration;
  ParamSet params;
  size_t stride = 1;
  bool no_scan = false;
  bool json = false;
};

nlohmann::json intrinsicsJson(const PinholeIntrinsics& k) {
  return {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}};
}

std::string intrinsicsText(const PinholeIntrinsics& k) {
  std::ostringstream s;
  s << k.width << "x" << k.height << "  fx " << std::fixed << std::setprecision(2) << k.fx << "  fy "
    << k.fy << "  cx " << k.cx << "  cy " << k.cy;
  return s.str();
}

void runInfo(const InfoArgs& a) {
  auto rec = openFromFlags(a.path, a.rec, a.calibration, a.params);
  const RgbdCalibration& c = rec->calibration();
  DepthStats stats;
  if (!a.no_scan) {
    ProgressBar bar("scanning depth");
    stats = scanDepthStats(*rec, a.stride, 2, [&](size_t d, size_t t) { bar.update(d, t); });
  }
  const bool has_color = !rec->info(0).color_path.empty();
  const Eigen::Vector3d t = c.T_color_depth.translation();
  if (a.json) {
    nlohmann::json j = {
        {"path", rec->root().string()},
        {"format", rec->format()},
        {"frames", rec->size()},
        {"ground_truth_frames", rec->groundTruthCount()},
        {"has_color", has_color},
        {"depth_intrinsics", intrinsicsJson(c.depth)},
        {"color_intrinsics", intrinsicsJson(c.color)},
        {"registered", c.registered()},
        {"T_color_depth_translation_m", {t.x(), t.y(), t.z()}},
        {"depth_units_per_m", c.depth_units_per_m},
        {"notes", rec->notes()}};
    if (!a.no_scan)
      j["depth"] = {{"frames_scanned", stats.frames_scanned}, {"min_m", stats.min_m},
                    {"max_m", stats.max_m}, {"median_m", stats.median_m},
                    {"min_raw", stats.min_raw}, {"max_raw", stats.max_raw},
                    {"valid_fraction", stats.valid_fraction}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "recording     " << rec->root().string() << "\n"
            << "format        " << rec->format() << "\n"
            << "frames        " << rec->size() << "  (" << rec->info(0).name << " ... "
            << rec->info(rec->size() - 1).name << ")\n"
            << "ground truth  "
            << (rec->hasGroundTruth() ? "yes, " + std::to_string(rec->groundTruthCount()) + " frames with a pose"
                                      : std::string("no"))
            << "\n"
            << "depth camera  " << intrinsicsText(c.depth) << "  (" << c.depth_units_per_m << " units/m)\n";
  if (has_color) {
    std::cout << "colour camera " << intrinsicsText(c.color) << "\n"
              << "registration  "
              << (c.registered() ? std::string("colour and depth share one camera")
                                 : "colour resampled onto depth; depth->colour translation (" +
                                       std::to_string(t.x()) + ", " + std::to_string(t.y()) + ", " +
                                       std::to_string(t.z()) + ") m")
              << "\n";
  } else {
    std::cout << "colour        none\n";
  }
  if (!a.no_scan) {
    std::cout << std::fixed << std::setprecision(3) << "depth range   " << stats.min_m << " - " << stats.max_m
              << " m  (raw " << stats.min_raw << " - " << stats.max_raw << "), median " << stats.median_m
              << " m, " << std::setprecision(1) << 100.0 * stats.valid_fraction << " % valid, over "
              << stats.frames_scanned << " frame" << (stats.frames_scanned == 1 ? "" : "s") << "\n";
  }
  for (const auto& n : rec->notes()) std::cout << "note          " << n << "\n";
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  auto* cmd = app.add_subcommand("info", "Print what a recording holds: format, frames, image sizes, "
                                         "intrinsics, depth range, ground truth");
  cmd->add_option("recording", args->path, "Recording folder (or a single depth image file)")->required();
  addRecordingFlags(*cmd, args->rec, args->calibration, args->params);
  cmd->add_option("--stride", args->stride, "Scan every N-th frame for the depth range")
      ->check(CLI::PositiveNumber)->default_val(1);
  cmd->add_flag("--no-scan", args->no_scan, "Skip the depth-range scan (reads no images)");
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->callback([args] { setExitCode(runGuarded([&] { runInfo(*args); })); });
}

}  // namespace facet::cli
