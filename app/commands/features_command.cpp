// facet features DIR --frames A:B --out OUT: per frame, the planar surface
// segments (with outlines) and 3-D line segments as JSON, and an overlay PNG
// (colour with the lines | segments with outlines and lines).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/commands/cli_common.h"
#include "core/error.h"
#include "core/descriptors/describer.h"
#include "core/features/extractor.h"
#include "core/features/overlay.h"
#include "core/point_cloud.h"
#include "maps/features_json.h"

namespace fs = std::filesystem;

namespace facet::cli {

namespace {

struct FeaturesArgs {
  std::string path;
  RecordingOptions rec;
  std::string calibration;
  std::string frames = "0:1";
  std::string out;
  std::string descriptors = "HSV16S";
  ParamSet params;
};

void runFeatures(const FeaturesArgs& a) {
  auto rec = openFromFlags(a.path, a.rec, a.calibration, a.params);
  size_t first, last;
  parseRange(a.frames, rec->size(), &first, &last);
  fs::create_directories(a.out);
  const BackProjector bp(rec->calibration());
  features::FeatureExtractor extractor(rec->calibration().depth, features::featureOptionsFromParams(a.params));
  OrganizedCloud cloud;
  features::FrameFeatures feats;
  std::unique_ptr<descriptors::SurfaceDescriber> describer;
  if (a.descriptors != "none")
    describer = std::make_unique<descriptors::SurfaceDescriber>(descriptors::parseDescriptorList(a.descriptors),
                                                              descriptors::describerOptionsFromParams(a.params));
  descriptors::FrameDescriptors descs;
  double descriptors_ms = 0;
  ProgressBar bar("features");
  size_t total_planes = 0, total_lines = 0;
  double planes_ms = 0, outlines_ms = 0, lines_ms = 0;
  for (size_t i = first; i < last; ++i) {
    const Frame f = rec->load(i);
    bp.run(f.depth_raw, &cloud);
    extractor.run(cloud, f.color_registered, &feats);
    total_planes += feats.planes.segments.size();
    total_lines += feats.lines.lines.size();
    planes_ms += feats.planes_ms, outlines_ms += feats.outlines_ms, lines_ms += feats.lines_ms;
    maps::FeaturesJsonInfo info{rec->root().string(), i, f.info.name};
    if (describer) {
      describer->run(feats.planes.labels, int(feats.planes.segments.size()), f.color_registered, f.color_valid, &descs);
      descriptors_ms += descs.total_ms;
      info.descriptors = &descs;
    }
    char stem[32];
    std::snprintf(stem, sizeof stem, "%06zu", i);
    maps::writeFeaturesJson(fs::path(a.out) / (std::string(stem) + ".json"), feats, info);
    const cv::Mat overlay = features::drawFeatureOverlay(f.color_registered, feats, f.info.name);
    const fs::path png = fs::path(a.out) / (std::string(stem) + ".png");
    if (!cv::imwrite(png.string(), overlay)) throw InputError(png.string(), "cannot write the PNG");
    bar.update(i - first + 1, last - first);
  }
  const double n = double(last - first);
  std::fprintf(stderr,
               "facet: %zu frames, %zu plane segments, %zu line segments -> %s\n"
               "       mean per frame: planes %.1f ms, outlines %.1f ms, lines %.1f ms, descriptors %.1f ms (wall time, "
               "this machine)\n",
               last - first, total_planes, total_lines, a.out.c_str(), planes_ms / n, outlines_ms / n, lines_ms / n,
               descriptors_ms / n);
}

}  // namespace

void addFeaturesCommand(CLI::App& app) {
  auto a = std::make_shared<FeaturesArgs>();
  auto* cmd = app.add_subcommand("features", "Extract planar surface segments (with outlines) and 3-D line segments "
                                             "per frame: a JSON and an overlay PNG each");
  cmd->add_option("recording", a->path, "Recording folder (or a single depth image file)")->required();
  addRecordingFlags(*cmd, a->rec, a->calibration, a->params);
  cmd->add_option("--frames", a->frames, "Frame range A:B (B exclusive), A: or A")->default_val("0:1");
  cmd->add_option("--out,-o", a->out, "Output folder")->required();
  cmd->add_option("--descriptors", a->descriptors,
                  "Colour/texture descriptors of each plane in the JSON, comma-separated, or none")
      ->default_val(a->descriptors);
  addParamFlags(*cmd, a->params, "extract");
  addParamFlags(*cmd, a->params, "planes");
  addParamFlags(*cmd, a->params, "outline");
  addParamFlags(*cmd, a->params, "lines");
  addParamFlags(*cmd, a->params, "descriptors");
  cmd->callback([a] { setExitCode(runGuarded([&] { runFeatures(*a); })); });
}

}  // namespace facet::cli
