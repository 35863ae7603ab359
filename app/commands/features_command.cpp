// facet features DIR --frames A:B --out OUT: per frame, the planar surface
// segments as JSON and an overlay PNG (colour | segments). 3-D line segments
// are not extracted yet ([3/7] is in progress), so the JSON holds planes only.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/commands/cli_common.h"
#include "core/error.h"
#include "core/features/planes.h"
#include "core/point_cloud.h"

namespace fs = std::filesystem;

namespace facet::cli {

namespace {

struct FeaturesArgs {
  std::string path;
  RecordingOptions rec;
  std::string calibration;
  std::string frames = "0:1";
  std::string out;
  ParamSet params;
};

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

cv::Vec3b segmentColor(int i) {
  // Well-separated hues by the golden angle; fixed so overlays compare across runs.
  const double h = std::fmod(i * 137.508, 360.0) / 2.0;
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h, 170, 230)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr.at<cv::Vec3b>(0, 0);
}

void runFeatures(const FeaturesArgs& a) {
  auto rec = openFromFlags(a.path, a.rec, a.calibration, a.params);
  size_t first, last;
  parseRange(a.frames, rec->size(), &first, &last);
  fs::create_directories(a.out);
  const BackProjector bp(rec->calibration());
  features::PlaneSegmenter segmenter(rec->calibration().depth);
  OrganizedCloud cloud;
  features::PlaneSegmentation seg;
  ProgressBar bar("features");
  size_t total_segments = 0;
  for (size_t i = first; i < last; ++i) {
    const Frame f = rec->load(i);
    bp.run(f.depth_raw, &cloud);
    segmenter.run(cloud, &seg);
    total_segments += seg.segments.size();
    nlohmann::json planes = nlohmann::json::array();
    for (size_t k = 0; k < seg.segments.size(); ++k) {
      const features::PlaneSegment& s = seg.segments[k];
      const Eigen::Matrix3d& C = s.cov_s1_s2_rho;
      planes.push_back({{"id", k},
                        {"n_camera", {s.n_camera.x(), s.n_camera.y(), s.n_camera.z()}},
                        {"rho_m", s.rho_m},
                        {"centroid_camera_m", {s.centroid_camera_m.x(), s.centroid_camera_m.y(), s.centroid_camera_m.z()}},
                        {"pixels", s.pixel_count},
                        {"area_m2", s.area_m2},
                        {"bbox_px", {s.bbox_px[0], s.bbox_px[1], s.bbox_px[2], s.bbox_px[3]}},
                        {"cov_s1_s2_rho", {C(0, 0), C(0, 1), C(0, 2), C(1, 1), C(1, 2), C(2, 2)}},
                        {"normalised_rms", s.normalised_rms}});
    }
    nlohmann::json j = {{"recording", rec->root().string()}, {"frame", i}, {"name", f.info.name},
                        {"conventions", "camera frame x right, y down, z forward, metres; n towards the camera, "
                                        "n.p = rho; cov_s1_s2_rho upper triangle (00 01 02 11 12 22)"},
                        {"planes", planes}};
    char stem[32];
    std::snprintf(stem, sizeof stem, "%06zu", i);
    const fs::path json_path = fs::path(a.out) / (std::string(stem) + ".json");
    std::ofstream json_out(json_path);
    json_out << j.dump(1) << "\n";
    if (!json_out.flush()) throw InputError(json_path, "cannot write the JSON");

    // Overlay: colour (or grey depth) on the left, segments on the right.
    cv::Mat left = f.color_registered.empty() ? cv::Mat(f.depth_raw.size(), CV_8UC3, cv::Scalar::all(0)) : f.color_registered.clone();
    cv::Mat right(f.depth_raw.size(), CV_8UC3, cv::Scalar::all(0));
    for (int v = 0; v < right.rows; ++v)
      for (int u = 0; u < right.cols; ++u) {
        const int id = seg.labels.at<int32_t>(v, u);
        if (id >= 0) right.at<cv::Vec3b>(v, u) = segmentColor(id);
      }
    cv::Mat overlay;
    cv::hconcat(left, right, overlay);
    cv::putText(overlay, f.info.name + ": " + std::to_string(seg.segments.size()) + " planes", {8, 22},
                cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    const fs::path png = fs::path(a.out) / (std::string(stem) + ".png");
    if (!cv::imwrite(png.string(), overlay)) throw InputError(png, "cannot write the PNG");
    bar.update(i - first + 1, last - first);
  }
  std::cerr << "facet: " << (last - first) << " frames, " << total_segments << " plane segments -> " << a.out << "\n";
}

}  // namespace

void addFeaturesCommand(CLI::App& app) {
  auto a = std::make_shared<FeaturesArgs>();
  auto* cmd = app.add_subcommand("features", "Extract planar surface segments per frame: a JSON and an overlay PNG "
                                             "each (3-D line segments are not extracted yet)");
  cmd->add_option("recording", a->path, "Recording folder (or a single depth image file)")->required();
  addRecordingFlags(*cmd, a->rec, a->calibration, a->params);
  cmd->add_option("--frames", a->frames, "Frame range A:B (B exclusive), A: or A")->default_val("0:1");
  cmd->add_option("--out,-o", a->out, "Output folder")->required();
  cmd->callback([a] { setExitCode(runGuarded([&] { runFeatures(*a); })); });
}

}  // namespace facet::cli
