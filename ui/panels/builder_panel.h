// The "Builder" panel: the local model builder. From the open recording
// into the open map: "Add this frame", "Add frames" (a list such as
// 700,702 or the current frame +- k), with the new model's name, tags and
// notes; "New empty map" for the recording's camera; "Build map" from the
// recording (automatic keyframes, every N or a list, a frame range, the
// output path) with a progress bar and Cancel; and, for the selected local
// model, its surfaces and lines with an "ignore" tick (a person, a moved
// chair: recognition skips it) and a label each, every change undoable.
//
// The commands are StudioBuilder's and StudioMap's (no logic here beyond
// the typed text).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "ui/studio_builder.h"
#include "ui/studio_model.h"

namespace facet::ui {

class BuilderPanel {
 public:
  void draw(StudioModel& model);
  StudioBuilder& builder() { return builder_; }
  MapBuildForm& form() { return form_; }

 private:
  void drawSources(StudioModel& model);
  void drawAddModel(StudioModel& model);
  void drawBuildMap(StudioModel& model);
  void drawJob(StudioModel& model);
  void drawFeatures(StudioModel& model);

  StudioBuilder builder_;
  ModelAnnotations notes_;
  std::string frame_list_ = "";
  int around_k_ = 2, around_step_ = 2;
  std::string empty_map_path_ = "/tmp/new.facetmap";
  bool empty_replace_ = false;
  MapBuildForm form_;
  std::string out_path_ = "/tmp/built.facetmap";
  std::string frame_list_build_;
  // Feature labels being typed, keyed by (kind 0 surface / 1 line, index);
  // refilled when the map or the selection changes.
  std::map<std::pair<int, int>, std::string> labels_;
  uint64_t labels_version_ = ~uint64_t(0);
  int labels_id_ = -2;
  int feature_tab_ = 0;
};

}  // namespace facet::ui
