// Facet Studio's main loop on a render backend chosen by name:
//   window  a GLFW window with ImGui's GLFW platform backend and its OpenGL3
//           renderer; closes on the window's close button, Esc or Ctrl+Q.
//   egl     headless: no platform backend (display size and time step are set
//           by hand, no input), ImGui drawn into an OffscreenTarget. For
//           screenshots, tests and CI; needs --frames.
// Keys (window): Left/Right step a frame, Space plays or pauses, Ctrl+Z
// undoes a map edit, Ctrl+Y or Ctrl+Shift+Z redoes it (not while typing).
// Not here: docking or saved layouts (ImGui 1.86 has no docking; the panels
// are tiled by the app), file dialogs.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "ui/studio_model.h"
#include "ui/studio_script.h"

namespace facet::ui {

struct StudioOptions {
  std::string backend = "window";  // see render::glBackends()
  int width_px = 1280;             // window / headless image size
  int height_px = 800;
  int frames = 0;                    // run this many UI frames, then return; 0 = until closed
  std::filesystem::path screenshot;  // after the last frame, the whole UI as a PNG ("" = none)
  bool capture_last_frame = false;   // keep the last frame's image in the result (tests)
  // Scripted input (ui/studio_script.h), run from the first frame; the studio
  // ends when the script ends (or after `frames`, whichever comes first).
  std::vector<ScriptCommand> script;
  std::filesystem::path script_file;  // for messages

  // Throws std::invalid_argument saying what is wrong (size, frames, egl without frames).
  void check() const;
};

struct StudioRunResult {
  int frames_rendered = 0;
  double seconds = 0;          // wall time of the loop
  size_t scenes_drawn = 0;     // 3-D view redraws (the view is redrawn only when it changed)
  cv::Mat last_frame_bgr;      // the last frame's whole UI, when screenshot or capture_last_frame
  cv::Rect viewport_rect_px;   // where the 3-D view's image was in that frame
  cv::Rect map_panel_rect_px;  // the map panel's tile in that frame (display units; pixels headless)
  std::string gl_description;  // GL version / renderer
  // The script's outcome: "" or why it stopped (the line and the reason),
  // its `measure` sections, and what ran.
  int window_width_px = 0, window_height_px = 0;  // the window's size when it closed (window backend)
  std::string script_error;
  std::vector<FrameTimeStats> measurements;
  std::vector<std::string> script_log;
  double fps() const { return seconds > 0 ? frames_rendered / seconds : 0; }
};

// Runs the studio on `model`. Throws render::RenderUnavailable when the
// backend cannot start here, std::invalid_argument for bad options or an
// unknown backend, InputError when the screenshot cannot be written.
// All GL objects are released before the context is destroyed.
StudioRunResult runStudio(StudioModel& model, const StudioOptions& options);

}  // namespace facet::ui
