// facet export-ply DIR --frame N --out cloud.ply: one frame as a coloured
// point cloud for MeshLab / CloudCompare / Open3D.
#include <iostream>

#include "app/commands/cli_common.h"
#include "core/error.h"
#include "core/point_cloud.h"
#include "maps/ply_export.h"

namespace facet::cli {

namespace {

struct ExportArgs {
  std::string path;
  RecordingOptions rec;
  std::string calibration;
  ParamSet params;
  size_t frame = 0;
  std::string out;
  bool world = false;
};

void runExport(const ExportArgs& a) {
  auto rec = openFromFlags(a.path, a.rec, a.calibration, a.params);
  if (a.frame >= rec->size())
    throw InputError(rec->root(), "--frame " + std::to_string(a.frame) + " is out of range (0.." +
                                      std::to_string(rec->size() - 1) + ")");
  const Frame frame = rec->load(a.frame);
  if (a.world && !frame.info.T_world_camera)
    throw InputError(rec->root(), "--world needs a ground-truth pose, and frame " + frame.info.name + " has none");
  OrganizedCloud cloud;
  BackProjector(rec->calibration()).run(frame.depth_raw, &cloud);
  const Eigen::Isometry3d T = a.world ? *frame.info.T_world_camera : Eigen::Isometry3d::Identity();
  const size_t n = writePly(a.out, cloud, frame.color_registered, T);
  std::cerr << "facet: wrote " << n << " points of " << frame.info.name << " ("
            << (a.world ? "world" : "camera") << " frame) to " << a.out << "\n";
}

}  // namespace

void addExportCommand(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export-ply", "Write a frame's coloured point cloud as binary PLY");
  cmd->add_option("recording", a->path, "Recording folder (or a single depth image file)")->required();
  addRecordingFlags(*cmd, a->rec, a->calibration, a->params);
  cmd->add_option("--frame", a->frame, "Frame index (0-based)")->default_val(0);
  cmd->add_option("--out,-o", a->out, "Output .ply file")->required();
  cmd->add_flag("--world", a->world, "Transform into the world frame by the ground-truth pose");
  cmd->callback([a] { setExitCode(runGuarded([&] { runExport(*a); })); });
}

}  // namespace facet::cli
