#include "ui/panels/status_bar.h"

#include <imgui.h>

#include <algorithm>

#include "ui/panels/widgets.h"

namespace facet::ui {

void drawStatusBar(const StudioModel& model, const StatusInfo& info) {
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(10, 3));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowBorderSize, 0.f);
  const bool open = ImGui::Begin("##status", nullptr,
                                 kTiledPanelFlags | ImGuiWindowFlags_NoTitleBar |
                                     ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoInputs);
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
    ImGui::TextColored(dimTextColor(), "%s  \xc2\xb7  %s", info.backend.c_str(), info.gl_description.c_str());
    const char* keys = "Left/Right: step   Space: play/pause   Ctrl+Z/Y: undo/redo   Esc: quit";
    const float keys_x = ImGui::GetWindowWidth() - ImGui::CalcTextSize(keys).x - 10;
    ImGui::SameLine();
    if (ImGui::GetCursorPosX() + 18 < keys_x) {  // a narrow window drops the hint, not the renderer
      ImGui::SameLine(keys_x);
      ImGui::TextColored(dimTextColor(), "%s", keys);
    }
  }
  ImGui::End();
}

}  // namespace facet::ui
