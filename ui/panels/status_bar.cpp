#include "ui/panels/status_bar.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

#include "ui/panels/widgets.h"

namespace facet::ui {

void drawStatusBar(StudioModel& model, const StatusInfo& info) {
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(10, 3));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowBorderSize, 0.f);
  const bool open = ImGui::Begin("##status", nullptr,
                                 kTiledPanelFlags | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
  ImGui::PopStyleVar(2);
  if (open) {
    // Frame time, not frames per second: an idle studio draws only on input.
    ImGui::TextColored(dimTextColor(), "UI %.1f ms/frame", info.ui_frame_ms);
    ImGui::SameLine(0, 18);
    if (model.playing())
      ImGui::TextColored(accentColor(), "playing at %.0f frames/s", model.playbackFps());
    else
      ImGui::TextColored(dimTextColor(), "paused");
    ImGui::SameLine(0, 18);
    JobRunner& jobs = model.jobs();
    if (const JobProgress* p = jobs.progress()) {
      // The running job: its title, a bar (or the stage alone while the total is unknown) and Cancel.
      ImGui::TextColored(accentColor(), "%s", jobs.title().c_str());
      ImGui::SameLine();
      const float f = p->fraction();
      const std::string stage = p->stage();
      char overlay[160];
      if (!stage.empty())  // the job's own words ("frame 206 of 1000") say it best
        std::snprintf(overlay, sizeof overlay, "%s", stage.c_str());
      else if (f >= 0)
        std::snprintf(overlay, sizeof overlay, "%zu / %zu", p->done(), p->total());
      else
        std::snprintf(overlay, sizeof overlay, "working...");
      ImGui::ProgressBar(f >= 0 ? f : 0.f, ImVec2(260, ImGui::GetTextLineHeight() + 2), overlay);
      ImGui::SameLine();
      if (smallButton("Cancel")) jobs.cancel();
      tooltip("Stop the background job; nothing it would have changed is kept.");
    } else if (!jobs.lastMessage().empty()) {
      ImGui::TextColored(jobs.lastFailed() ? errorColor() : dimTextColor(), "%s", jobs.lastMessage().c_str());
    } else {
      ImGui::TextColored(dimTextColor(), "%s  \xc2\xb7  %s", info.backend.c_str(), info.gl_description.c_str());
    }
    const char* keys = "Left/Right: step   Space: play   Ctrl+Z/Y: undo/redo";
    const float help_w = ImGui::CalcTextSize("? Help (F1)").x + 2 * ImGui::GetStyle().FramePadding.x;
    const float keys_x = ImGui::GetWindowWidth() - ImGui::CalcTextSize(keys).x - help_w - 24;
    ImGui::SameLine();
    if (ImGui::GetCursorPosX() + 18 < keys_x) {  // a narrow window drops the hint, not the job
      ImGui::SameLine(keys_x);
      ImGui::TextColored(dimTextColor(), "%s", keys);
    }
    ImGui::SameLine(ImGui::GetWindowWidth() - help_w - 10);
    if (smallButton("? Help (F1)")) model.view().help_open = !model.view().help_open;
    tooltip("Shortcuts, and which tab does what");
  }
  ImGui::End();
}

}  // namespace facet::ui
