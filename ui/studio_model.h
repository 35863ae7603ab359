// The state of Facet Studio as a plain model: the open recording (or why it
// could not be opened), the current frame and what is derived from it (the
// organised cloud and the scene geometry of the 3-D view), playback, and
// the map being edited (StudioMap, ui/studio_map.h).
//
// Panels read it and change it only through the command methods below, so
// the behaviour is testable without a window or a GL context. No ImGui and
// no GL here.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "core/params.h"
#include "core/point_cloud.h"
#include "core/recording.h"
#include "render/scene_geometry.h"
#include "ui/map_scene.h"
#include "ui/studio_jobs.h"
#include "ui/studio_localize.h"
#include "ui/studio_map.h"
#include "ui/studio_tabs.h"

namespace facet::ui {

struct StudioModelOptions {
  // The 3-D view draws at most about this many points: the cloud is
  // subsampled by a pixel stride so llvmpipe stays interactive (~0.18 us a point).
  int max_view_points = 150000;
  float frustum_depth_m = 0.4f;  // far rectangle of the drawn camera frustum
  float axes_length_m = 0.15f;
  // Playback rate when the recording's timestamps give none (frames per second).
  double default_fps = 30.0;
};

// What the studio shows: the tabs (ui/studio_tabs.h), the help overlay, the
// frame overlay and the 3-D view's state.
struct StudioView {
  LeftPanel left = LeftPanel::Recording;
  RightPanel right = RightPanel::Frame;
  bool help_open = false;  // the help overlay (F1)
  bool frame_features = false;  // the frame panel shows the features on the colour image
  SceneView scene;         // what the 3-D view shows (ui/map_scene.h)
};

class StudioModel {
 public:
  explicit StudioModel(StudioModelOptions options = {});
  ~StudioModel();

  // --- commands -----------------------------------------------------------
  // Opens `path` and shows its first frame. On failure keeps the previous
  // recording and frame, stores the message in openError() and returns false.
  bool openRecording(const std::filesystem::path& path, const RecordingOptions& options = {});
  // Shows frame `index`, clamped to the recording (no-op without one).
  void setFrame(long index);
  // Moves by `delta` frames, clamped at the ends (keys and buttons: stepping
  // past the last frame should not jump back to the first).
  void step(int delta);
  void togglePlay();
  void setPlaying(bool playing);
  // Advances playback by `elapsed_s` of wall time. Playback wraps around to
  // the first frame and moves at most one frame per call, so a slow frame
  // load drops frames instead of building a backlog.
  void tick(double elapsed_s);

  // --- queries ------------------------------------------------------------
  bool hasRecording() const { return recording_ != nullptr; }
  const Recording* recording() const { return recording_.get(); }
  // The same, for a background job that must outlive a change of recording.
  std::shared_ptr<const Recording> sharedRecording() const { return recording_; }
  size_t frameCount() const { return recording_ ? recording_->size() : 0; }
  // The last open failure ("" after a successful open).
  const std::string& openError() const { return open_error_; }
  // Why the current frame could not be decoded ("" when it was).
  const std::string& frameError() const { return frame_error_; }
  // What was asked for last (shown in the recording panel's fields).
  const std::filesystem::path& requestedPath() const { return requested_path_; }
  const RecordingOptions& requestedOptions() const { return requested_options_; }

  size_t frameIndex() const { return frame_index_; }
  // The decoded current frame; nullptr without a recording or on a frame error.
  const Frame* frame() const { return frame_ ? frame_.get() : nullptr; }
  // In the depth camera frame, metres.
  const OrganizedCloud& cloud() const { return cloud_; }
  // The 3-D view's geometry, in the current frame's camera frame (world
  // frames of recordings differ and are often not gravity-aligned; the
  // camera frame always has "up" = -y).
  const render::SceneGeometry& geometry() const { return geometry_; }
  int viewStride() const { return view_stride_; }
  // Changes whenever frame(), cloud() and geometry() change, so views can
  // re-upload only then.
  uint64_t frameVersion() const { return frame_version_; }
  // Changes when a different recording is opened (views reset their camera).
  uint64_t recordingVersion() const { return recording_version_; }
  bool playing() const { return playing_; }
  double playbackFps() const { return playback_fps_; }
  const StudioModelOptions& options() const { return options_; }

  // The map editor's state; its commands are StudioMap's.
  StudioMap& map() { return map_; }
  const StudioMap& map() const { return map_; }

  // The parameter registry's values for this session (the settings panel
  // edits them; the builder, the frame's feature overlay and the localiser
  // read them). paramsVersion() changes on every change, so derived results
  // can be recomputed.
  const ParamSet& params() const { return params_; }
  // Range-checked (core/params.h); refused values leave the set unchanged
  // and return false with the reason in *error (when given).
  bool setParam(const std::string& name, double value, std::string* error = nullptr);
  // Back to the registry's defaults, then `overrides` (a map's build values).
  void resetParams(const std::vector<std::pair<std::string, double>>& overrides = {});
  uint64_t paramsVersion() const { return params_version_; }
  // Once per UI frame (and by scripts and tests after opening a map): when
  // another map was opened since the last call, the parameters become the
  // map's build values, so queries and new local models are processed the
  // way the map was built. Edits of the open map do not reset them.
  void sync();
  // Where the parameter values came from, for the settings panel:
  // "defaults", "the values of map kitchen.facetmap"; "" after an edit.
  const std::string& paramsOrigin() const { return params_origin_; }

  // Long work in the background (one job at a time); the studio polls it
  // every UI frame and shows its progress with a Cancel button.
  JobRunner& jobs() { return jobs_; }
  const JobRunner& jobs() const { return jobs_; }

  // The localisation debugger's state; its commands are StudioLocalize's.
  StudioLocalize& localize() { return localize_; }
  const StudioLocalize& localize() const { return localize_; }

  // Which panels are shown.
  StudioView& view() { return view_; }
  const StudioView& view() const { return view_; }

 private:
  void loadCurrentFrame();

  StudioModelOptions options_;
  // Shared with builder jobs, which keep reading it on their thread while
  // the operator may open another recording.
  std::shared_ptr<const Recording> recording_;
  std::unique_ptr<BackProjector> back_projector_;
  std::string open_error_, frame_error_;
  std::filesystem::path requested_path_;
  RecordingOptions requested_options_;
  size_t frame_index_ = 0;
  std::unique_ptr<Frame> frame_;
  OrganizedCloud cloud_;
  render::SceneGeometry geometry_;
  int view_stride_ = 1;
  uint64_t frame_version_ = 0, recording_version_ = 0;
  bool playing_ = false;
  double playback_fps_ = 30.0;
  double play_clock_s_ = 0;  // wall time since the last playback step
  StudioMap map_;
  StudioLocalize localize_;
  StudioView view_;
  ParamSet params_;
  uint64_t params_version_ = 0;
  uint64_t synced_map_opened_ = 0;  // map().openedVersion() when sync() last looked
  std::string params_origin_ = "defaults";
  // Last member: destroyed first, so a running job is cancelled and joined
  // while everything it might read still exists.
  JobRunner jobs_;
};

}  // namespace facet::ui
