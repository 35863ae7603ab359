// The one-line status bar at the bottom of the studio: UI frame time, the
// render backend and GL renderer, and the keyboard shortcuts.
#pragma once

#include <string>

#include "ui/studio_model.h"

namespace facet::ui {

struct StatusInfo {
  double ui_frame_ms = 0;      // CPU + GL time of one UI frame, without idle waiting (running mean)
  double scene_draw_ms = 0;    // last 3-D view redraw
  std::string backend;         // "window" or "egl"
  std::string gl_description;  // GL version / renderer
};

// Draws a borderless bar window; the caller sets its position and size.
// Shows the running background job's progress with Cancel (else the last
// job's outcome), and the help button.
void drawStatusBar(StudioModel& model, const StatusInfo& info);

}  // namespace facet::ui
