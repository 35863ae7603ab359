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
  int width = 1280, height = 800;
  float yaw_deg = 35.f, pitch_deg = 25.f, distance_scale = 1.f, point_size = 2.f;
  int stride = 1;
};

void runRender(const RenderArgs& a) {
  auto rec = openFromFlags(a.path, a.rec, a.calibration);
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
  render::appendCloud(cloud, frame.color_registered, I, a.stride, &geometry);
  render::appendFrustum(rec->calibration().depth, I, 0.4f, cv::Vec3b(255, 200, 40), &geometry);
  render::appendAxes(I, 0.15f, &geometry);

  render::ContextOptions copts;
  copts.width = a.width, copts.height = a.height, copts.visible = false;
  auto ctx = render::createGlContext(a.backend, copts);
  const render::OrbitView view =
      render::defaultFrameView(geometry, I, a.yaw_deg, a.pitch_deg, a.distance_scale);
  render::DrawStyle style;
  style.point_size_px = a.point_size;
  const cv::Mat image = render::renderOffscreen(geometry, view.camera(), a.width, a.height, style);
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
  addRecordingFlags(*cmd, a->rec, a->calibration);
  cmd->add_option("--frame", a->frame, "Frame index (0-based)")->default_val(0);
  cmd->add_option("--out,-o", a->out, "Output PNG")->default_val("shot.png");
  cmd->add_option("--backend", a->backend, "Render backend: egl (headless) or window (GLFW)")
      ->default_val("egl");
  cmd->add_option("--width", a->width, "Image width in pixels")->check(CLI::Range(16, 8192))->default_val(1280);
  cmd->add_option("--height", a->height, "Image height in pixels")->check(CLI::Range(16, 8192))->default_val(800);
  cmd->add_option("--yaw-deg", a->yaw_deg, "View yaw around the camera's up axis")->default_val(35);
  cmd->add_option("--pitch-deg", a->pitch_deg, "View elevation above the camera")->check(CLI::Range(-89, 89))->default_val(25);
  cmd->add_option("--distance-scale", a->distance_scale, "Multiply the automatic view distance")
      ->check(CLI::Range(0.05, 20.0))->default_val(1);
  cmd->add_option("--point-size", a->point_size, "Point size in pixels")->check(CLI::Range(1.0, 32.0))->default_val(2);
  cmd->add_option("--stride", a->stride, "Draw every N-th pixel in u and v")->check(CLI::Range(1, 64))->default_val(1);
  cmd->callback([a] { setExitCode(runGuarded([&] { runRender(*a); })); });
}

}  // namespace facet::cli
