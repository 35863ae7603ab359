// ICL-NUIM / Redwood in the Open3D layout: image/ (or color/) and depth/ with
// numbered files, an Open3D PinholeCameraIntrinsic JSON, an optional
// rgbd.match pairing list and an optional .log camera-to-world trajectory.
#include <algorithm>
#include <fstream>
#include <tuple>

#include "core/error.h"
#include "core/image_io.h"
#include "core/recording.h"
#include "core/text_formats.h"
#include "core/text_parse.h"

namespace fs = std::filesystem;

namespace facet {

namespace {

std::vector<fs::path> imageFiles(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".ppm" || ext == ".pgm")
      out.push_back(e.path());
  }
  if (ec) throw InputError(dir, "cannot list the folder: " + ec.message());
  // Numbered files in numeric order: ICL-NUIM also ships unpadded names
  // (0.png ... 1508.png), where name order would put 10.png before 2.png
  // and give frame 2 the pose of frame 10.
  auto number = [](const fs::path& p) -> std::string {
    const std::string stem = p.stem().string();
    if (stem.empty() || !std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return {};
    const size_t nz = stem.find_first_not_of('0');
    return nz == std::string::npos ? "0" : stem.substr(nz);
  };
  // Key: numbered names first, by value, then the others; ties by name.
  auto key = [&](const fs::path& p) {
    const std::string n = number(p);
    return std::make_tuple(n.empty(), n.size(), n, p);
  };
  std::sort(out.begin(), out.end(), [&](const fs::path& a, const fs::path& b) { return key(a) < key(b); });
  return out;
}

}  // namespace

std::unique_ptr<Recording> openIclRecording(const fs::path& dir, const RecordingOptions& o) {
  auto rec = std::make_unique<detail::MutableRecording>("icl");
  rec->root() = dir;
  const fs::path color_dir = fs::is_directory(dir / "image") ? dir / "image" : dir / "color";

  std::vector<std::pair<fs::path, fs::path>> pairs;  // depth, colour
  if (fs::exists(dir / "rgbd.match")) {
    std::ifstream in(dir / "rgbd.match");
    if (!in) throw InputError(dir / "rgbd.match", "cannot open for reading");
    text::LineReader reader(in, (dir / "rgbd.match").string());
    text::Line line;
    while (reader.next(line)) {
      text::expectTokens(line, 2, reader.source(), "depth file and colour file");
      pairs.emplace_back(dir / std::string(line.tokens[0]), dir / std::string(line.tokens[1]));
    }
  } else {
    const auto depth = imageFiles(dir / "depth");
    const auto color = imageFiles(color_dir);
    if (depth.size() != color.size())
      throw InputError(dir, std::to_string(depth.size()) + " depth images but " +
                                std::to_string(color.size()) + " colour images, and no rgbd.match pairs them");
    for (size_t i = 0; i < depth.size(); ++i) pairs.emplace_back(depth[i], color[i]);
  }
  if (pairs.empty()) throw InputError(dir / "depth", "holds no depth images");

  std::map<int, Eigen::Isometry3d> poses;
  fs::path log;
  for (const char* n : {"trajectory.log", "groundtruth.log", "livingroom1-traj.log"})
    if (fs::exists(dir / n)) { log = dir / n; break; }
  if (!log.empty()) poses = readRedwoodLog(log);

  for (const auto& [d, c] : pairs) {
    FrameInfo f;
    f.index = int(rec->frames().size());
    f.name = d.stem().string();
    f.timestamp_s = f.index / 30.0;
    f.depth_path = d;
    f.color_path = c;
    // Redwood logs number frames from 0 in file order.
    auto it = poses.find(f.index);
    if (it != poses.end()) f.T_world_camera = it->second;
    rec->frames().push_back(std::move(f));
  }
  if (!log.empty()) rec->notes().push_back("ground truth: " + log.filename().string());

  const cv::Size size = readImageSize(rec->frames().front().depth_path);
  fs::path json;
  for (const char* n : {"camera_primesense.json", "camera_intrinsic.json", "intrinsic.json"})
    if (fs::exists(dir / n)) { json = dir / n; break; }
  if (!json.empty()) {
    rec->calib().depth = readOpen3dIntrinsics(json);
    rec->notes().push_back("intrinsics: " + json.filename().string());
  } else {
    PinholeIntrinsics k;
    k.width = size.width, k.height = size.height;
    k.fx = k.fy = 525.0, k.cx = (size.width - 1) / 2.0, k.cy = (size.height - 1) / 2.0;
    rec->calib().depth = k;
    rec->notes().push_back("intrinsics: PrimeSense default fx = fy = 525 (no camera JSON)");
  }
  rec->calib().color = rec->calib().depth;
  rec->calib().depth_units_per_m = 1000.0;
  detail::finishOpening(*rec, o);
  return rec;
}

}  // namespace facet
