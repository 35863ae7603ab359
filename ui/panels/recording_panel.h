// The "Recording" panel: which recording is open and what it holds. A path
// field (Enter or Open opens it), the format and an optional calibration
// file; then format, frame count, intrinsics, depth unit, ground truth and
// the reader's notes. A failed open is shown here in red; the previous
// recording stays open.
#pragma once

#include <string>

#include "ui/studio_model.h"

namespace facet::ui {

class RecordingPanel {
 public:
  // Draws the panel as an ImGui window (position and size set by the caller).
  void draw(StudioModel& model);

 private:
  bool initialized_ = false;  // fields are filled from the model once
  std::string path_, calibration_;
  int format_index_ = 0;  // into the panel's list: auto, then recordingFormats()
};

}  // namespace facet::ui
