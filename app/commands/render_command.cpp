// facet render DIR --frame N --out shot.png: the frame's coloured point cloud
// and its camera frustum seen from a virtual viewpoint, rendered offscreen.
#include <opencv2/imgcodecs.hpp>
#include <iostream>

#include "app/commands/cli_common.h"
#include "core/error.h"
#include "core/point_cloud.h"
#include "render/gl_context.h"
#include "render/snapshot.h"

namespace facet::cli {

namespace {

struct RenderArgs {
  std::string path;
  RecordingOptions rec;
  std::string calibration;
  size_t frame = 0;
  std::string out = "shot.png";
  std::string backend = "egl";
  ParamSet params;  // render.* and recording.* from the registry
};

void runRender(const RenderArgs& a) {
  auto rec = openFromFlags(a.path, a.rec, a.calibration, a.params);
  if (a.frame >= rec->size())
    throw InputError(rec->root(), "--frame " + std::to_string(a.frame) + " is out of range (0.." +
                                      std::to_string(rec->size() - 1) + ")");
  const Frame frame = rec->load(a.frame);
  OrganizedCloud cloud;
  BackProjector(rec->calibration()).run(frame.depth_raw, &cloud);
  if (cloud.valid_count == 0)
    throw InputError(frame.info.depth_path, "has no valid depth reading: nothing to render");

  // Drawn in the frame's own camera frame: world frames of recordings differ
  // and are often not gravity-aligned, the camera frame always has "up" = -y.
  render::SceneGeometry geometry;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const ParamSet& p = a.params;
  render::appendCloud(cloud, frame.color_registered, I, p.getInt("render.stride_px"), &geometry);
  render::appendFrustum(rec->calibration().depth, I, float(p.get("render.frustum_depth_m")),
                        cv::Vec3b(255, 200, 40), &geometry);
  render::appendAxes(I, 0.15f, &geometry);

  render::ContextOptions copts;
  const int width = p.getInt("render.width_px"), height = p.getInt("render.height_px");
  copts.width = width, copts.height = height, copts.visible = false;
  auto ctx = render::createGlContext(a.backend, copts);
  const render::OrbitView view =
      render::defaultFrameView(geometry, I, float(p.get("render.yaw_deg")), float(p.get("render.pitch_deg")),
                               float(p.get("render.distance_scale")));
  render::DrawStyle style;
  style.point_size_px = float(p.get("render.point_size_px"));
  const cv::Mat image = render::renderOffscreen(geometry, view.camera(), width, height, style);
  if (!cv::imwrite(a.out, image)) throw InputError(a.out, "cannot write the PNG");
  std::cerr << "facet: rendered " << geometry.points.size() << " points of " << frame.info.name
            << " with " << ctx->backend() << " (" << ctx->describe() << ") -> " << a.out << "\n";
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render", "Render a frame's coloured point cloud and camera frustum "
                                           "from a virtual viewpoint into a PNG (headless, EGL)");
  cmd->add_option("recording", a->path, "Recording folder (or a single depth image file)")->required();
  addRecordingFlags(*cmd, a->rec, a->calibration, a->params);
  cmd->add_option("--frame", a->frame, "Frame index (0-based)")->default_val(0);
  cmd->add_option("--out,-o", a->out, "Output PNG")->default_val("shot.png");
  cmd->add_option("--backend", a->backend, "Render backend: egl (headless) or window (GLFW)")
      ->default_val("egl");
  addParamFlags(*cmd, a->params, "render");
  cmd->callback([a] { setExitCode(runGuarded([&] { runRender(*a); })); });
}

}  // namespace facet::cli
