// Runs the scripts of ui/script_parse.h (the command list and its syntax
// are there) against the real studio UI: headless through EGL, or the
// window under Xvfb. No GL here; the ImGui io is fed by the studio loop.
#pragma once

#include <imgui.h>

#include <filesystem>
#include <string>
#include <vector>

#include "ui/script_parse.h"
#include "ui/studio_model.h"

namespace facet::ui {

// Frame-time statistics between `measure begin` and `measure end`.
struct FrameTimeStats {
  int frames = 0;
  double mean_ms = 0, median_ms = 0, p90_ms = 0, max_ms = 0;
  double fps() const { return mean_ms > 0 ? 1000.0 / mean_ms : 0; }
};

// Runs a parsed script frame by frame. The studio calls, every UI frame:
//   beforeFrame(io, model)  after the platform backend's NewFrame and before
//                           ImGui::NewFrame: feeds this frame's input;
//   afterFrame(ms)          with the frame's work time.
// A command that cannot be carried out (a target not on screen, a job that
// failed or timed out, a recording that did not open) stops the script with
// failed() and a message naming the line.
class ScriptRunner {
 public:
  ScriptRunner(std::vector<ScriptCommand> commands, std::filesystem::path file);

  void beforeFrame(ImGuiIO& io, StudioModel& model);
  void afterFrame(double frame_ms);

  bool finished() const { return done_; }
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  // Set by `screenshot PATH` for the frame being drawn; the studio writes
  // it after rendering and calls screenshotTaken().
  const std::filesystem::path& screenshotRequest() const { return screenshot_; }
  void screenshotTaken() { screenshot_.clear(); }
  const std::vector<FrameTimeStats>& measurements() const { return measurements_; }
  // What ran, one line per command ("12 click Map/Undo"), for logs.
  const std::vector<std::string>& log() const { return log_; }

 private:
  bool step(ImGuiIO& io, StudioModel& model);  // one command's work this frame; true when it is done
  void fail(const std::string& message);
  ImVec2 targetCentre(const std::string& name, float fx = 0.5f, float fy = 0.5f);

  std::vector<ScriptCommand> commands_;
  std::filesystem::path file_;
  size_t next_ = 0;
  int phase_ = 0;            // progress within the current command
  int wait_frames_ = 0;      // frames left of a wait
  double wait_started_s_ = 0;
  int retries_ = 0;          // frames spent looking for a click's target
  bool done_ = false;
  std::string error_;
  std::filesystem::path screenshot_;
  ImVec2 mouse_ = ImVec2(-1, -1);
  bool mouse_down_[3] = {false, false, false};
  bool measuring_ = false;
  std::vector<double> frame_ms_;
  std::vector<FrameTimeStats> measurements_;
  std::vector<std::string> log_;
  int pending_key_ = -1;  // a key held for one frame
  bool pending_ctrl_ = false, pending_shift_ = false;
};

}  // namespace facet::ui
