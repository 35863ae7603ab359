// Microsoft 7-Scenes sequence folder: frame-NNNNNN.color.{png,jpg},
// frame-NNNNNN.depth.png (mm, 0 and 65535 invalid), frame-NNNNNN.pose.txt
// (4x4 camera-to-world) and camera-intrinsics.txt (3x3 K of the depth camera).
// Colour and depth are NOT registered in 7-Scenes; pass a calibration file
// (assets/calibration/7scenes-kinect.json) to resample colour onto depth.
#include <algorithm>
#include <map>

#include "core/error.h"
#include "core/image_io.h"
#include "core/recording.h"
#include "core/text_formats.h"

namespace fs = std::filesystem;

namespace facet {

std::unique_ptr<Recording> openSevenScenesRecording(const fs::path& dir, const RecordingOptions& o) {
  auto rec = std::make_unique<detail::MutableRecording>("7scenes");
  rec->root() = dir;
  std::map<int, std::string> stems;  // frame number -> "frame-NNNNNN"
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    const std::string suffix = ".depth.png";
    if (n.rfind("frame-", 0) != 0 || n.size() <= suffix.size() + 6 ||
        n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string digits = n.substr(6, n.size() - 6 - suffix.size());
    // (not ::isdigit: a char of a UTF-8 name is negative, undefined for it)
    const auto is_digit = [](char ch) { return ch >= '0' && ch <= '9'; };
    if (digits.empty() || digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), is_digit)) continue;
    stems[std::stoi(digits)] = n.substr(0, n.size() - suffix.size());
  }
  if (ec) throw InputError(dir, "cannot list the folder: " + ec.message());
  if (stems.empty()) throw InputError(dir, "no frame-NNNNNN.depth.png files");

  size_t missing_pose = 0;
  for (const auto& [number, stem] : stems) {
    FrameInfo f;
    f.index = int(rec->frames().size());
    f.name = stem;
    f.timestamp_s = number / 30.0;  // 7-Scenes frames are ~30 Hz and carry no stamps
    f.depth_path = dir / (stem + ".depth.png");
    for (const char* ext : {".color.png", ".color.jpg"})
      if (fs::exists(dir / (stem + ext))) { f.color_path = dir / (stem + ext); break; }
    if (f.color_path.empty())
      throw InputError(dir / (stem + ".color.png"), "file does not exist (nor .color.jpg)");
    const fs::path pose = dir / (stem + ".pose.txt");
    if (fs::exists(pose)) f.T_world_camera = readPoseMatrix(pose);
    else ++missing_pose;
    rec->frames().push_back(std::move(f));
  }
  if (missing_pose && missing_pose < stems.size())
    rec->notes().push_back(std::to_string(missing_pose) + " frames have no pose file");

  const cv::Size size = readImageSize(rec->frames().front().depth_path);
  const fs::path kfile = dir / "camera-intrinsics.txt";
  if (fs::exists(kfile)) {
    rec->calib().depth = readIntrinsicsMatrix(kfile, size.width, size.height);
    rec->notes().push_back("intrinsics: camera-intrinsics.txt (colour assumed the same)");
  } else {
    PinholeIntrinsics k;
    k.width = size.width, k.height = size.height;
    k.fx = k.fy = 585.0, k.cx = 320.0, k.cy = 240.0;
    rec->calib().depth = k;
    rec->notes().push_back("intrinsics: 7-Scenes default fx = fy = 585 (no camera-intrinsics.txt)");
  }
  rec->calib().color = rec->calib().depth;
  rec->calib().depth_units_per_m = 1000.0;
  if (!o.calibration_file)
    rec->notes().push_back("colour is not registered to depth in 7-Scenes; pass --calibration "
                           "assets/calibration/7scenes-kinect.json to resample it");
  detail::finishOpening(*rec, o);
  return rec;
}

}  // namespace facet
