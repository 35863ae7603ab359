// The local model builder's commands (ui/studio_builder.h): checks on the
// UI thread, image processing in a job, results applied in its Finish.
#include "ui/studio_builder.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "core/error.h"
#include "core/recognition/map_builder.h"

namespace facet::ui {

namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> splitTags(const std::string& csv) {
  std::vector<std::string> tags;
  std::stringstream in(csv);
  std::string item;
  while (std::getline(in, item, ',')) {
    item = trim(item);
    if (!item.empty() && std::find(tags.begin(), tags.end(), item) == tags.end()) tags.push_back(item);
  }
  return tags;
}

std::string cameraText(const PinholeIntrinsics& K) {
  char b[120];
  std::snprintf(b, sizeof b, "%dx%d f %.1f/%.1f c %.1f/%.1f", K.width, K.height, K.fx, K.fy, K.cx, K.cy);
  return b;
}

std::string plural(size_t n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// Gravity in the map frame, from any local model that knows it (the map's
// poses carry it into a new model's frame); zero when none does.
Eigen::Vector3d mapGravity(const recognition::Map& map) {
  if (!map.poses_known) return Eigen::Vector3d::Zero();
  for (const recognition::LocalModel& m : map.models)
    if (!m.gravity.isZero()) return (m.T_map_model.linear() * m.gravity).normalized();
  return Eigen::Vector3d::Zero();
}

}  // namespace

bool StudioBuilder::fail(const std::string& message) {
  message_ = message;
  failed_ = true;
  return false;
}

bool StudioBuilder::succeed(const std::string& message) {
  message_ = message;
  failed_ = false;
  return true;
}

std::string StudioBuilder::cannotAddReason(const StudioModel& model) {
  if (!model.hasRecording()) return "no recording is open (Recording panel)";
  const recognition::Map* map = model.map().map();
  if (!map) return "no map is open: open one (Map panel) or create an empty one below";
  if (model.map().readOnly())
    return "the open map is read-only (Save as in the Map panel writes an editable copy)";
  const PinholeIntrinsics& rec_K = model.recording()->calibration().depth;
  if (!compatibleDepthCameras(map->camera, rec_K))
    return "the recording's camera (" + cameraText(rec_K) + ") is not the map's (" + cameraText(map->camera) +
           "): its local models would not match";
  return "";
}

std::vector<std::string> StudioBuilder::paramsUnlikeMap(const StudioModel& model) {
  std::vector<std::string> names;
  const recognition::Map* map = model.map().map();
  if (!map) return names;
  ParamSet built;
  for (const auto& [name, value] : map->params) {
    try {
      built.set(name, value);
    } catch (const std::exception&) {
      // A parameter of another version: compared at its default.
    }
  }
  for (const auto& entry : recognition::mapBuildParams(model.params()))
    if (built.get(entry.first) != entry.second) names.push_back(entry.first);
  return names;
}

bool StudioBuilder::parseFrameList(const std::string& text, size_t frame_count, std::vector<int>* frames,
                                   std::string* error) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  auto bad = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  while (std::getline(in, item, ',')) {
    item = trim(item);
    if (item.empty()) continue;
    const size_t dash = item.find('-', 1);
    long a = 0, b = 0;
    try {
      size_t used = 0;
      a = std::stol(item.substr(0, dash), &used);
      if (trim(item.substr(0, dash)).size() != used) throw std::invalid_argument(item);
      b = a;
      if (dash != std::string::npos) {
        const std::string rest = trim(item.substr(dash + 1));
        b = std::stol(rest, &used);
        if (rest.size() != used) throw std::invalid_argument(item);
      }
    } catch (const std::exception&) {
      return bad("'" + item + "' is not a frame number or a range like 700-704");
    }
    if (b < a) return bad("the range '" + item + "' runs backwards");
    for (long f = a; f <= b; ++f) {
      if (f < 0 || size_t(f) >= frame_count)
        return bad("frame " + std::to_string(f) + " is out of range (the recording has frames 0-" +
                   std::to_string(long(frame_count) - 1) + ")");
      if (std::find(out.begin(), out.end(), int(f)) == out.end()) out.push_back(int(f));
      if (out.size() > 64) return bad("more than 64 frames for one local model: pick a few views");
    }
  }
  if (out.empty()) return bad("no frame given (e.g. 700,702 or 700-704)");
  *frames = out;
  return true;
}

std::vector<int> StudioBuilder::framesAround(size_t current, int k, int step, size_t frame_count) {
  std::vector<int> out;
  if (frame_count == 0) return out;
  const long c = std::min<long>(long(current), long(frame_count) - 1);
  out.push_back(int(c));
  step = std::max(1, step);
  k = std::max(0, k);
  for (long f = c - long(k) * step; f <= c + long(k) * step; f += step)
    if (f >= 0 && f < long(frame_count) && f != c) out.push_back(int(f));
  return out;
}

bool StudioBuilder::addCurrentFrame(StudioModel& model, const ModelAnnotations& notes) {
  if (!model.hasRecording()) return fail("no recording is open (Recording panel)");
  return addFrames(model, {int(model.frameIndex())}, notes);
}

bool StudioBuilder::addFrames(StudioModel& model, const std::vector<int>& frames,
                              const ModelAnnotations& notes) {
  const std::string why = cannotAddReason(model);
  if (!why.empty()) return fail("cannot add: " + why);
  if (model.jobs().busy()) return fail("wait for '" + model.jobs().title() + "' to finish (or cancel it)");
  if (frames.empty()) return fail("no frame given");
  const std::shared_ptr<const Recording> rec = model.sharedRecording();
  const recognition::Map& map = *model.map().map();
  for (int f : frames)
    if (f < 0 || size_t(f) >= rec->size())
      return fail("frame " + std::to_string(f) + " is out of range (0-" + std::to_string(rec->size() - 1) +
                  ")");
  for (int f : frames) {
    if (rec->info(size_t(f)).T_world_camera) continue;
    if (frames.size() > 1)
      return fail("frame " + std::to_string(f) +
                  " has no pose: fusing several frames into one local model needs their poses");
    if (map.poses_known && !map.models.empty())
      return fail("frame " + std::to_string(f) +
                  " has no pose, and the map's local models are placed by their poses");
  }
  const recognition::FrameProcessorOptions processing = recognition::frameProcessorOptionsFromParams(
      model.params(), map.descriptor.empty() ? "none" : map.descriptor);
  const Eigen::Vector3d gravity_world = mapGravity(map);
  const fs::path map_path = model.map().path();
  const PinholeIntrinsics camera = map.camera;
  StudioModel* m = &model;  // outlives its jobs (JobRunner is its last member)
  const bool started = model.jobs().start(kAddModelJob, [=](JobProgress& progress) -> JobRunner::Finish {
    progress.set(0, frames.size());
    progress.setStage("processing " + plural(frames.size(), "frame"));
    auto built = std::make_shared<recognition::LocalModel>(
        recognition::buildLocalModel(*rec, processing, frames, gravity_world));
    progress.set(frames.size(), frames.size());
    if (progress.cancelled()) throw JobCancelled{};
    if (!notes.name.empty()) built->name = notes.name;
    for (const std::string& tag : splitTags(notes.tags))
      if (std::find(built->tags.begin(), built->tags.end(), tag) == built->tags.end())
        built->tags.push_back(tag);
    if (!notes.notes.empty()) built->notes = notes.notes;
    return [m, built, map_path, camera, n = frames.size()]() -> std::string {
      // The operator may have opened another map while the frames were processed.
      const recognition::Map* now = m->map().map();
      if (!now || m->map().path() != map_path || now->camera != camera)
        throw std::runtime_error("the map changed while the frames were processed: nothing was added");
      const size_t surfaces = built->surfaces.size(), lines = built->lines.size();
      if (!m->map().addModel(*built)) throw std::runtime_error(m->map().lastMessage());
      return "added local model " + std::to_string(m->map().selectedId()) + " from " + plural(n, "frame") +
             " (" + plural(surfaces, "surface") + ", " + plural(lines, "line") + ")";
    };
  });
  if (!started) return fail(model.jobs().lastMessage());
  return succeed("processing " + plural(frames.size(), "frame") + "...");
}

bool StudioBuilder::addFrameList(StudioModel& model, const std::string& text, const ModelAnnotations& notes) {
  if (!model.hasRecording()) return fail("no recording is open (Recording panel)");
  std::vector<int> frames;
  std::string error;
  if (!parseFrameList(text, model.frameCount(), &frames, &error)) return fail("frame list: " + error);
  return addFrames(model, frames, notes);
}

bool StudioBuilder::createEmptyMap(StudioModel& model, const fs::path& path, bool replace) {
  if (!model.hasRecording()) return fail("no recording is open: a new map takes its camera");
  if (model.jobs().busy()) return fail("wait for '" + model.jobs().title() + "' to finish (or cancel it)");
  recognition::Map map;
  map.camera = model.recording()->calibration().depth;
  map.descriptor = "HSV16S";
  map.source = model.recording()->root().string();
  map.poses_known = model.recording()->hasGroundTruth();
  map.params = recognition::mapBuildParams(model.params());
  if (!model.map().createMap(path, map, replace)) return fail(model.map().lastMessage());
  return succeed(model.map().lastMessage());
}

bool StudioBuilder::buildMap(StudioModel& model, const MapBuildForm& form) {
  if (!model.hasRecording()) return fail("no recording is open (Recording panel)");
  if (model.jobs().busy()) return fail("wait for '" + model.jobs().title() + "' to finish (or cancel it)");
  if (form.out_path.empty()) return fail("give the path of the new map");
  std::error_code ec;
  if (!form.replace && fs::exists(form.out_path, ec))
    return fail(form.out_path.string() + " exists: choose another path or allow replacing it");
  if (model.map().hasMap() &&
      fs::weakly_canonical(form.out_path, ec) == fs::weakly_canonical(model.map().path(), ec))
    return fail("that is the open map: choose another path for the new one");
  const std::shared_ptr<const Recording> rec = model.sharedRecording();
  recognition::MapBuildOptions mo;
  mo.selection = form.selection;
  mo.every_n = form.every_n;
  mo.keyframes.min_translation_m = form.keyframe_translation_m;
  mo.keyframes.min_axis_turn_deg = form.keyframe_turn_deg;
  mo.first = form.first;
  mo.last = form.last;
  mo.fuse_radius_m = form.fuse_radius_m;
  mo.threads = std::max(1, form.threads);
  if (form.selection == "list") {
    std::string error;
    if (!parseFrameList(form.frame_list, rec->size(), &mo.frames, &error))
      return fail("frame list: " + error);
  }
  // Said now rather than after a minute of work: the selection is cheap.
  size_t frame_total = 0;
  try {
    for (const auto& g : recognition::selectMapFrames(*rec, mo)) frame_total += g.size();
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  const std::string descriptor = form.descriptor.empty() ? "none" : form.descriptor;
  recognition::FrameProcessorOptions processing;
  try {
    processing = recognition::frameProcessorOptionsFromParams(model.params(), descriptor);
  } catch (const std::exception& e) {
    return fail(std::string("descriptor: ") + e.what());
  }
  const auto params = recognition::mapBuildParams(model.params());
  const fs::path out = form.out_path;
  const bool replace = form.replace;
  StudioModel* m = &model;
  const bool started = model.jobs().start(kBuildMapJob, [=](JobProgress& progress) -> JobRunner::Finish {
    progress.set(0, frame_total);
    progress.setStage("frame 0 of " + std::to_string(frame_total));
    // Throwing from the progress callback stops buildMap early: parallelFor
    // stops handing out frames and rethrows once its threads have stopped.
    auto map = std::make_shared<recognition::Map>(
        recognition::buildMap(*rec, processing, mo, [&](size_t done, size_t total) {
          progress.set(done, total);
          progress.setStage("frame " + std::to_string(done) + " of " + std::to_string(total));
          if (progress.cancelled()) throw JobCancelled{};
        }));
    if (progress.cancelled()) throw JobCancelled{};
    map->params = params;
    progress.setStage("writing the map");
    return [m, map, out, replace]() -> std::string {
      if (!m->map().createMap(out, *map, replace)) throw std::runtime_error(m->map().lastMessage());
      size_t images = 0;
      for (const auto& lm : map->models) images += lm.source_frames.size();
      return "built " + out.filename().string() + ": " + plural(map->models.size(), "local model") +
             " from " + plural(images, "frame");
    };
  });
  if (!started) return fail(model.jobs().lastMessage());
  return succeed("building a map from " + plural(frame_total, "frame") + "...");
}

}  // namespace facet::ui
