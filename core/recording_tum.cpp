// TUM RGB-D benchmark layout (https://cvg.cit.tum.de/data/datasets/rgbd-dataset):
// depth.txt and rgb.txt list "timestamp path"; depth is 16-bit PNG at 5000
// units per metre; groundtruth.txt holds camera-to-world poses at ~100 Hz.
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/image_io.h"
#include "core/recording.h"
#include "core/text_formats.h"

namespace fs = std::filesystem;

namespace facet {

namespace {

// The ROS default calibration unless the folder names a Freiburg sensor
// whose published intrinsics are known.
PinholeIntrinsics tumIntrinsics(const fs::path& dir, int w, int h, std::string* note) {
  PinholeIntrinsics k;
  k.width = w;
  k.height = h;
  const std::string name = dir.filename().string() + dir.parent_path().filename().string();
  if (name.find("freiburg1") != std::string::npos) {
    k.fx = 517.3, k.fy = 516.5, k.cx = 318.6, k.cy = 255.3;
    *note = "intrinsics: TUM Freiburg 1 (from the folder name)";
  } else if (name.find("freiburg2") != std::string::npos) {
    k.fx = 520.9, k.fy = 521.0, k.cx = 325.1, k.cy = 249.7;
    *note = "intrinsics: TUM Freiburg 2 (from the folder name)";
  } else if (name.find("freiburg3") != std::string::npos) {
    k.fx = 535.4, k.fy = 539.2, k.cx = 320.1, k.cy = 247.6;
    *note = "intrinsics: TUM Freiburg 3 (from the folder name)";
  } else {
    k.fx = k.fy = 525.0;
    k.cx = (w - 1) / 2.0;
    k.cy = (h - 1) / 2.0;
    *note = "intrinsics: TUM/ROS default fx = fy = 525 (no calibration file given)";
  }
  return k;
}

}  // namespace

std::unique_ptr<Recording> openTumRecording(const fs::path& dir, const RecordingOptions& o) {
  auto rec = std::make_unique<detail::MutableRecording>("tum");
  rec->root() = dir;
  if (!fs::exists(dir / "depth.txt")) throw InputError(dir / "depth.txt", "file does not exist (a TUM recording needs it)");
  const std::vector<StampedFile> depth = readTumFileList(dir / "depth.txt");
  std::vector<StampedFile> rgb;
  if (fs::exists(dir / "rgb.txt")) rgb = readTumFileList(dir / "rgb.txt");
  else rec->notes().push_back("no rgb.txt: depth only");
  if (depth.empty()) throw InputError(dir / "depth.txt", "lists no depth images");

  // Greedy one-to-one association by smallest time difference, as the TUM
  // tools' associate.py does: collect candidate pairs, take the closest first.
  struct Cand { double dt; size_t d, c; };
  std::vector<Cand> cands;
  for (size_t d = 0; d < depth.size(); ++d) {
    const double t = depth[d].timestamp_s;
    auto it = std::lower_bound(rgb.begin(), rgb.end(), t - o.max_pair_gap_s,
                               [](const StampedFile& f, double x) { return f.timestamp_s < x; });
    for (; it != rgb.end() && it->timestamp_s <= t + o.max_pair_gap_s; ++it)
      cands.push_back({std::abs(it->timestamp_s - t), d, size_t(it - rgb.begin())});
  }
  std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
    return a.dt != b.dt ? a.dt < b.dt : a.d < b.d;
  });
  std::vector<long> color_of(depth.size(), -1);
  std::vector<char> color_used(rgb.size(), 0);
  for (const Cand& c : cands)
    if (color_of[c.d] < 0 && !color_used[c.c]) color_of[c.d] = long(c.c), color_used[c.c] = 1;

  std::vector<StampedPose> gt;
  const bool has_gt = fs::exists(dir / "groundtruth.txt");
  if (has_gt) gt = readTumTrajectory(dir / "groundtruth.txt");

  size_t unpaired = 0;
  for (size_t d = 0; d < depth.size(); ++d) {
    if (!rgb.empty() && color_of[d] < 0) { ++unpaired; continue; }
    FrameInfo f;
    f.index = int(rec->frames().size());
    f.timestamp_s = depth[d].timestamp_s;
    char name[32];
    std::snprintf(name, sizeof name, "%.6f", f.timestamp_s);
    f.name = name;
    f.depth_path = dir / depth[d].file;
    if (color_of[d] >= 0) f.color_path = dir / rgb[size_t(color_of[d])].file;
    Eigen::Isometry3d T;
    // Ground truth runs at ~100 Hz; a gap of more than 0.1 s is a tracking loss.
    if (has_gt && interpolatePose(gt, f.timestamp_s, 0.1, &T)) f.T_world_camera = T;
    rec->frames().push_back(std::move(f));
  }
  if (unpaired)
    rec->notes().push_back(std::to_string(unpaired) + " depth images have no colour image within " +
                           std::to_string(int(o.max_pair_gap_s * 1000)) + " ms and were skipped");
  if (rec->frames().empty())
    throw InputError(dir, "no depth image has a colour image within " +
                              std::to_string(int(o.max_pair_gap_s * 1000)) + " ms");

  const cv::Size size = readImageSize(rec->frames().front().depth_path);
  std::string note;
  rec->calib().depth = tumIntrinsics(dir, size.width, size.height, &note);
  rec->calib().color = rec->calib().depth;
  rec->calib().depth_units_per_m = 5000.0;
  rec->notes().push_back(note);
  rec->notes().push_back("depth unit: 5000 per metre (TUM convention)");
  detail::finishOpening(*rec, o);
  return rec;
}

}  // namespace facet
