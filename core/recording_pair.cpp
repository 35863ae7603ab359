// A single RGB-D frame given as its depth image file; the colour image is
// found beside it by replacing "depth" with "color" (or "rgb") in the name:
// TUM_depth.png + TUM_color.png, frame.depth.png + frame.color.jpg.
// The depth unit is 1000 per metre unless the file is a TUM frame (name
// has the word "tum", or --format tum), where it is 5000; --depth-units-per-m
// overrides either.
#include <algorithm>
#include <cctype>

#include "core/error.h"
#include "core/image_io.h"
#include "core/recording.h"

namespace fs = std::filesystem;

namespace facet {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// "tum" as a word of the file name (TUM_depth.png, fr1-tum.depth.png), not
// inside one ("spectrum_depth.png", "costume.depth.png").
bool namesTumFrame(const std::string& filename) {
  const std::string n = lower(filename);
  for (size_t at = n.find("tum"); at != std::string::npos; at = n.find("tum", at + 1)) {
    const bool starts = at == 0 || !std::isalpha(static_cast<unsigned char>(n[at - 1]));
    const bool ends = at + 3 == n.size() || !std::isalpha(static_cast<unsigned char>(n[at + 3]));
    if (starts && ends) return true;
  }
  return false;
}

fs::path findColorBeside(const fs::path& depth) {
  const std::string name = depth.filename().string();
  const size_t at = lower(name).rfind("depth");
  if (at == std::string::npos) return {};
  for (const char* word : {"color", "rgb", "colour", "image"}) {
    std::string stem = name.substr(0, at) + word + name.substr(at + 5);
    stem = fs::path(stem).replace_extension().string();
    for (const char* ext : {".png", ".jpg", ".jpeg", ".ppm"})
      if (fs::exists(depth.parent_path() / (stem + ext))) return depth.parent_path() / (stem + ext);
  }
  return {};
}

}  // namespace

std::unique_ptr<Recording> openPairRecording(const fs::path& depth_file, const RecordingOptions& o) {
  std::error_code ec;
  if (!fs::is_regular_file(depth_file, ec)) throw InputError(depth_file, "is not a file");
  const bool tum = o.format == "tum" || namesTumFrame(depth_file.filename().string());
  auto rec = std::make_unique<detail::MutableRecording>(tum ? "tum-frame" : "pair");
  rec->root() = depth_file;
  FrameInfo f;
  f.name = depth_file.stem().string();
  f.depth_path = depth_file;
  f.color_path = findColorBeside(depth_file);
  if (f.color_path.empty()) rec->notes().push_back("no colour image found beside the depth image");
  rec->frames().push_back(f);

  const cv::Size size = readImageSize(depth_file);
  PinholeIntrinsics k;
  k.width = size.width, k.height = size.height;
  k.fx = k.fy = 525.0 * size.width / 640.0;
  k.cx = (size.width - 1) / 2.0, k.cy = (size.height - 1) / 2.0;
  rec->calib().depth = rec->calib().color = k;
  rec->notes().push_back("intrinsics: Kinect default fx = fy = 525 (pass --calibration to set them)");
  rec->calib().depth_units_per_m = tum ? 5000.0 : 1000.0;
  rec->notes().push_back(tum ? "depth unit: 5000 per metre (TUM frame)"
                             : "depth unit: assumed 1000 per metre (millimetres); pass --depth-units-per-m");
  detail::finishOpening(*rec, o);
  return rec;
}

}  // namespace facet
