#include "app/commands/cli_common.h"

#include <cmath>
#include <cstdio>
#include "core/point_cloud.h"
#include "core/recognition/local_model.h"
#include "maps/gltf_export.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/error.h"
#ifdef FACET_HAVE_RENDER
#include "render/gl_context.h"
#endif

namespace facet::cli {

void addRecordingFlags(CLI::App& cmd, RecordingOptions& opts, std::string& calibration_path,
                       ParamSet& params) {
  cmd.add_option("--format", opts.format, "Recording format: auto, tum, 7scenes, icl, pair")
      ->default_val("auto");
  cmd.add_option("--calibration", calibration_path,
                 "Calibration JSON applied over the recording's own intrinsics (e.g. "
                 "assets/calibration/7scenes-kinect.json registers 7-Scenes colour onto depth)");
  cmd.add_option("--depth-units-per-m", opts.depth_units_per_m,
                 "Raw depth value per metre (1000 = mm, 5000 = TUM); overrides the format's")
      ->check(CLI::PositiveNumber);
  addParamFlags(cmd, params, "recording");
}

std::unique_ptr<Recording> openFromFlags(const std::string& path, RecordingOptions opts,
                                         const std::string& calibration_path, const ParamSet& params) {
  opts.max_pair_gap_s = params.get("recording.max_pair_gap_s");
  if (!calibration_path.empty()) opts.calibration_file = calibration_path;
  return openRecording(path, opts);
}

void addParamFlags(CLI::App& cmd, ParamSet& params, const std::string& group) {
  for (const ParamSpec& p : paramSpecs()) {
    if (p.group() != group) continue;
    std::ostringstream desc;
    desc << p.description << " [" << p.name << ", default " << p.default_value << "]";
    const std::string name = p.name;
    auto* opt = cmd.add_option_function<double>(
        p.flag(),
        [&params, name, flag = p.flag()](double v) {
          try {
            params.set(name, v);
          } catch (const std::invalid_argument& e) {
            throw CLI::ValidationError(flag, e.what());
          }
        },
        desc.str());
    opt->check(CLI::Range(p.min_value, p.max_value));
    opt->type_name(p.integer ? "INT" : "NUMBER");
  }
  if (!cmd.get_option_no_throw("--set"))
    cmd.add_option_function<std::vector<std::string>>(
           "--set",
           [&params](const std::vector<std::string>& all) {
             for (const auto& a : all) {
               try {
                 params.setFromString(a);
               } catch (const std::invalid_argument& e) {
                 throw CLI::ValidationError("--set", e.what());
               }
             }
           },
           "Set any registry parameter: --set name=value (see `facet params`)")
        ->type_name("NAME=VALUE");
}

ProgressBar::ProgressBar(std::string label) : label_(std::move(label)), enabled_(isatty(STDERR_FILENO)) {}

ProgressBar::~ProgressBar() {
  if (enabled_ && last_permille_ >= 0) std::fprintf(stderr, "\r\033[K");
}

void ProgressBar::update(size_t done, size_t total) {
  if (!enabled_ || total == 0) return;
  const int permille = int(1000 * done / total);
  if (permille == last_permille_) return;
  last_permille_ = permille;
  const int width = 30, filled = width * permille / 1000;
  std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %zu/%zu", label_.c_str(), filled,
               "##############################", width - filled, "", permille / 10, done, total);
  std::fflush(stderr);
}

namespace {
int g_exit_code = kExitOk;
}
void setExitCode(int code) { g_exit_code = code; }
int exitCode() { return g_exit_code; }

#ifndef FACET_HAVE_RENDER
void addRenderCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Render a frame (unavailable: built with FACET_BUILD_GUI=OFF)");
  cmd->allow_extras();
  cmd->callback([] {
    std::cerr << "facet: render is not in this build (configure with -DFACET_BUILD_GUI=ON)\n";
    setExitCode(kExitUnavailable);
  });
}
#endif

int runGuarded(const std::function<void()>& body) {
  try {
    body();
    return kExitOk;
  } catch (const InputError& e) {
    std::cerr << "facet: " << e.what() << "\n";
    return kExitBadInput;
#ifdef FACET_HAVE_RENDER
  } catch (const render::RenderUnavailable& e) {
    std::cerr << "facet: rendering unavailable: " << e.what() << "\n";
    return kExitUnavailable;
#endif
  } catch (const std::invalid_argument& e) {
    std::cerr << "facet: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "facet: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

// "A:B" (B exclusive), "A:" (to the end) or "A" (one frame).
void parseRange(const std::string& text, size_t size, size_t* a, size_t* b) {
  const size_t colon = text.find(':');
  try {
    *a = std::stoul(text.substr(0, colon));
    *b = colon == std::string::npos ? *a + 1 : colon + 1 == text.size() ? size : std::stoul(text.substr(colon + 1));
  } catch (const std::exception&) {
    throw std::invalid_argument("--frames: expected A:B, A: or A, got '" + text + "'");
  }
  if (*a >= size || *b > size || *a >= *b)
    throw std::invalid_argument("--frames " + text + " is empty or outside 0:" + std::to_string(size));
}

Eigen::Vector3d parseDirection(const std::vector<double>& v, const std::string& flag) {
  if (v.empty()) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d g = v.size() == 3 ? Eigen::Vector3d(v[0], v[1], v[2]) : Eigen::Vector3d::Zero();
  if (!g.allFinite() || g.norm() < 1e-9) throw std::invalid_argument(flag + ": expected a direction X Y Z");
  return g.normalized();
}

void checkSameCamera(const PinholeIntrinsics& a, const Recording& rec, const std::string& map_path) {
  const PinholeIntrinsics& b = rec.calibration().depth;
  if (compatibleDepthCameras(a, b)) return;
  char text[400];
  std::snprintf(text, sizeof text,
                "was built with a %dx%d depth camera (fx %.1f, fy %.1f), but %s has %dx%d (fx %.1f, fy %.1f); "
                "segments and their noise model depend on the camera: build a map with this camera, or pass "
                "--any-camera",
                a.width, a.height, a.fx, a.fy, rec.root().string().c_str(), b.width, b.height, b.fx, b.fy);
  throw InputError(map_path, text);
}

ParamSet paramsOfMap(const recognition::Map& map, const std::string& map_path) {
  ParamSet params;
  for (const auto& [name, value] : map.params) {
    try {
      params.set(name, value);
    } catch (const std::exception& e) {
      throw InputError(map_path, std::string("stored parameter: ") + e.what());
    }
  }
  return params;
}

ColouredPoints framePoints(const Frame& frame, const OrganizedCloud& cloud, int stride_px) {
  ColouredPoints p;
  const cv::Mat& c = frame.color_registered;
  const bool colour = !c.empty() && c.type() == CV_8UC3 && c.cols == cloud.width && c.rows == cloud.height;
  for (int v = 0; v < cloud.height; v += stride_px)
    for (int u = 0; u < cloud.width; u += stride_px) {
      const float* q = cloud.at(u, v);
      if (!std::isfinite(q[2])) continue;
      p.points_model_m.emplace_back(q[0], q[1], q[2]);
      if (colour) {
        const cv::Vec3b bgr = c.at<cv::Vec3b>(v, u);
        p.rgb.push_back({bgr[2], bgr[1], bgr[0]});
      }
    }
  return p;
}

}  // namespace facet::cli
