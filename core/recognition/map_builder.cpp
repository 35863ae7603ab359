#include "core/recognition/map_builder.h"

#include <algorithm>
#include <memory>
#include <mutex>

#include "core/error.h"
#include "core/parallel.h"

namespace facet::recognition {

std::vector<std::vector<int>> selectMapFrames(const Recording& rec, const MapBuildOptions& o) {
  const int n = int(rec.size());
  const std::string where = rec.root().string();
  if (n == 0) throw InputError(where, "the recording has no frames");
  const int first = std::max(0, o.first), last = o.last < 0 ? n - 1 : std::min(o.last, n - 1);
  if (first > last)
    throw InputError(where, "the frame range " + std::to_string(o.first) + ":" + std::to_string(o.last) +
                                " selects nothing (the recording has " + std::to_string(n) + " frames)");
  std::string sel = o.selection;
  bool all_posed = true;
  for (int i = first; i <= last; ++i) all_posed = all_posed && rec.info(size_t(i)).T_world_camera.has_value();
  if (sel == "auto") sel = all_posed ? "keyframes" : "every";
  std::vector<int> picked;
  if (sel == "list") {
    if (o.frames.empty()) throw InputError(where, "no frames listed for the map");
    for (int f : o.frames) {
      if (f < 0 || f >= n)
        throw InputError(where, "frame " + std::to_string(f) + " is out of range (the recording has " +
                                    std::to_string(n) + " frames, 0-" + std::to_string(n - 1) + ")");
      picked.push_back(f);
    }
  } else if (sel == "every") {
    if (o.every_n < 1) throw InputError(where, "every_n must be at least 1");
    for (int i = first; i <= last; i += o.every_n) picked.push_back(i);
  } else if (sel == "keyframes") {
    if (!rec.hasGroundTruth())
      throw InputError(where, "keyframe selection needs camera poses and the recording has none "
                              "(use every-N frames or a frame list)");
    std::vector<std::optional<Eigen::Isometry3d>> poses;
    for (int i = first; i <= last; ++i) poses.push_back(rec.info(size_t(i)).T_world_camera);
    for (int k : selectKeyframes(poses, o.keyframes)) picked.push_back(first + k);
  } else {
    throw InputError(where, "unknown frame selection '" + o.selection + "' (auto, keyframes, every, list)");
  }
  if (picked.empty()) throw InputError(where, "no frame was selected for the map");
  // Groups: consecutive picks from (about) one camera centre.
  std::vector<std::vector<int>> groups;
  for (int f : picked) {
    const auto& T = rec.info(size_t(f)).T_world_camera;
    if (!groups.empty() && o.fuse_radius_m > 0 && T) {
      const auto& T0 = rec.info(size_t(groups.back().front())).T_world_camera;
      if (T0 && (T->translation() - T0->translation()).norm() <= o.fuse_radius_m) {
        groups.back().push_back(f);
        continue;
      }
    }
    groups.push_back({f});
  }
  return groups;
}

Map buildMap(const Recording& rec, const FrameProcessorOptions& processing, const MapBuildOptions& o,
             const BuildProgress& progress) {
  const auto groups = selectMapFrames(rec, o);
  std::vector<int> frames;
  for (const auto& g : groups) frames.insert(frames.end(), g.begin(), g.end());
  std::vector<LocalModel> per_frame(frames.size());
  FrameProcessorOptions map_processing = processing;
  map_processing.depth_thumbnail = false;  // a map keeps no depth images
  map_processing.map_extras = true;        // outlines, mean colours, thumbnails
  std::vector<std::unique_ptr<FrameProcessor>> workers(size_t(std::max(1, o.threads)));
  std::mutex mutex;
  size_t done = 0;
  parallelFor(frames.size(), o.threads, [&](size_t k, int w) {
    auto& proc = workers[size_t(w)];
    if (!proc) proc = std::make_unique<FrameProcessor>(rec.calibration(), map_processing);
    const Frame f = rec.load(size_t(frames[k]));
    per_frame[k] = proc->process(f);
    if (progress) {
      std::lock_guard<std::mutex> lock(mutex);
      progress(++done, frames.size());
    }
  });
  Map map;
  map.camera = rec.calibration().depth;
  map.descriptor = processing.descriptor == "none" ? "" : processing.descriptor;
  map.source = rec.root().string();
  map.poses_known = rec.hasGroundTruth();
  size_t k = 0;
  for (const auto& g : groups) {
    std::vector<LocalModel> parts;
    std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> T_first_part;
    const auto& T0 = rec.info(size_t(g.front())).T_world_camera;
    for (int f : g) {
      parts.push_back(std::move(per_frame[k++]));
      const auto& T = rec.info(size_t(f)).T_world_camera;
      T_first_part.push_back(T0 && T ? Eigen::Isometry3d(T0->inverse() * *T) : Eigen::Isometry3d::Identity());
    }
    LocalModel m = parts.size() == 1 ? std::move(parts[0])
                                     : fuseLocalModels(parts, T_first_part, processing.max_surfaces,
                                                       processing.max_lines);
    m.id = int(map.models.size());
    m.T_map_model = T0 ? *T0 : Eigen::Isometry3d::Identity();
    if (T0 && !o.gravity_world.isZero()) m.gravity = T0->linear().transpose() * o.gravity_world.normalized();
    map.models.push_back(std::move(m));
  }
  return map;
}

LocalModel buildLocalModel(const Recording& rec, const FrameProcessorOptions& processing, const std::vector<int>& frames,
                           const Eigen::Vector3d& gravity_world) {
  const std::string where = rec.root().string();
  if (frames.empty()) throw InputError(where, "no frame given for the local model");
  for (int f : frames)
    if (f < 0 || size_t(f) >= rec.size())
      throw InputError(where, "frame " + std::to_string(f) + " is out of range (0.." + std::to_string(rec.size() - 1) + ")");
  const auto& T0 = rec.info(size_t(frames.front())).T_world_camera;
  if (frames.size() > 1)
    for (int f : frames)
      if (!rec.info(size_t(f)).T_world_camera)
        throw InputError(where, "frame " + std::to_string(f) +
                                    " has no pose: fusing several images into one local model needs the poses");
  FrameProcessorOptions p = processing;
  p.depth_thumbnail = false;
  p.map_extras = true;
  FrameProcessor proc(rec.calibration(), p);
  std::vector<LocalModel> parts;
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> T_first_part;
  for (int f : frames) {
    parts.push_back(proc.process(rec.load(size_t(f))));
    const auto& T = rec.info(size_t(f)).T_world_camera;
    T_first_part.push_back(T0 && T ? Eigen::Isometry3d(T0->inverse() * *T) : Eigen::Isometry3d::Identity());
  }
  LocalModel m = parts.size() == 1 ? std::move(parts[0])
                                   : fuseLocalModels(parts, T_first_part, processing.max_surfaces, processing.max_lines);
  m.T_map_model = T0 ? *T0 : Eigen::Isometry3d::Identity();
  if (T0 && !gravity_world.isZero()) m.gravity = T0->linear().transpose() * gravity_world.normalized();
  return m;
}

std::vector<std::pair<std::string, double>> mapBuildParams(const ParamSet& params) {
  std::vector<std::pair<std::string, double>> out;
  for (const ParamSpec& spec : paramSpecs()) {
    const std::string g = spec.group();
    if (g == "planes" || g == "lines" || g == "descriptors" || spec.name == "recognition.model_surfaces" ||
        spec.name == "recognition.model_lines")
      out.push_back({spec.name, params.get(spec.name)});
  }
  return out;
}

}  // namespace facet::recognition
