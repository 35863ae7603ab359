// The local model builder of Facet Studio as a plain model (no ImGui, no
// GL): makes the current frame, or several frames taken at one viewpoint,
// a local model of the open map; creates an empty map for the open
// recording; and builds a whole map from the recording (automatic
// keyframes). The image processing runs as a job (StudioModel::jobs()) with
// progress and cancel; its result is applied in the job's Finish on the UI
// thread, through StudioMap's undoable commands.
//
// Commands that cannot start (no recording, no map, another camera, frames
// without poses, a job running) return false with the reason in
// lastMessage() and change nothing. What a started job did is the job's
// outcome (jobs().lastMessage()).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/params.h"
#include "ui/studio_model.h"

namespace facet::ui {

// What the operator types for a new local model; empty fields are not set.
struct ModelAnnotations {
  std::string name;
  std::string tags;  // comma-separated ("kitchen, east wall")
  std::string notes;
};

// The form of "Build a map from this recording" (recognition::MapBuildOptions
// plus where the map goes).
struct MapBuildForm {
  std::string selection = "auto";  // auto, keyframes, every, list
  int every_n = 30;
  double keyframe_translation_m = 0.25;
  double keyframe_turn_deg = 20.0;
  int first = 0, last = -1;  // frame range (last -1: to the end)
  std::string frame_list;    // selection "list": "0,150,300"
  double fuse_radius_m = 0.05;
  std::string descriptor = "HSV16S";
  std::filesystem::path out_path;
  bool replace = false;  // an existing file at out_path may be replaced
  int threads = 2;
};

// Job titles, so the panel can tell its own jobs' outcomes from others'.
inline constexpr const char* kAddModelJob = "Add local model";
inline constexpr const char* kBuildMapJob = "Build map";

class StudioBuilder {
 public:
  // --- commands -----------------------------------------------------------
  bool addCurrentFrame(StudioModel& model, const ModelAnnotations& notes = {});
  // Frames of the open recording fused into one local model in the first
  // one's frame (several need poses).
  bool addFrames(StudioModel& model, const std::vector<int>& frames, const ModelAnnotations& notes = {});
  // The same from typed text ("700,702", "700-704"); a bad list is refused
  // with parseFrameList's reason.
  bool addFrameList(StudioModel& model, const std::string& text, const ModelAnnotations& notes = {});
  // An empty map for the open recording's camera (then Add frames fills it).
  bool createEmptyMap(StudioModel& model, const std::filesystem::path& path, bool replace = false);
  // recognition::buildMap in a job; the map database is written and opened
  // when it completes (a cancelled build writes nothing).
  bool buildMap(StudioModel& model, const MapBuildForm& form);

  // --- queries ------------------------------------------------------------
  // Why frames of the open recording cannot be added to the open map now
  // ("" when they can): no recording, no map, read-only, another camera.
  static std::string cannotAddReason(const StudioModel& model);
  // The session's parameters that differ from the open map's build values
  // (names; empty without a map or when they agree): a new local model
  // would be processed unlike the map's others.
  static std::vector<std::string> paramsUnlikeMap(const StudioModel& model);
  const std::string& lastMessage() const { return message_; }
  bool lastFailed() const { return failed_; }

  // "700,702" or "700-704" (or both: "3, 10-12"); checked against the
  // recording's frame count. False with the reason in *error.
  static bool parseFrameList(const std::string& text, size_t frame_count, std::vector<int>* frames,
                             std::string* error);
  // The current frame first (the reference), then current-k .. current+k
  // in `step` strides, clamped to the recording.
  static std::vector<int> framesAround(size_t current, int k, int step, size_t frame_count);

 private:
  bool fail(const std::string& message);
  bool succeed(const std::string& message);
  std::string message_;
  bool failed_ = false;
};

}  // namespace facet::ui
