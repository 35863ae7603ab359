#include "ui/panels/help_overlay.h"

#include <imgui.h>

#include <algorithm>

#include "ui/panels/widgets.h"

namespace facet::ui {

namespace {

struct Shortcut {
  const char* keys;
  const char* what;
};
constexpr Shortcut kShortcuts[] = {
    {"F1", "this help"},
    {"Left / Right", "previous / next frame"},
    {"Space", "play / pause the recording"},
    {"Ctrl+Z", "undo the last map edit (saved in the map file)"},
    {"Ctrl+Y, Ctrl+Shift+Z", "redo"},
    {"[ / ]", "previous / next hypothesis (Localise tab)"},
    {"3-D view", "drag: orbit, right-drag: pan, wheel: zoom, double-click: reset, click: pick a feature"},
    {"Esc, Ctrl+Q", "close this help / quit"},
};

struct Task {
  const char* title;
  const char* steps;
};
constexpr Task kTasks[] = {
    {"Open a recording",
     "Recording tab: type the folder (TUM, 7-Scenes, ICL-NUIM or a single depth image) and press Open. "
     "7-Scenes needs the calibration assets/calibration/7scenes-kinect.json. Step with Left/Right or the "
     "slider of the Frame tab."},
    {"Build a map",
     "Builder tab, \"Build a map from this recording\": choose the keyframe rule and the output file, press "
     "Build map. The progress bar runs below; Cancel stops it and leaves no file behind. The new map opens "
     "in the Map tab."},
    {"Add a model, drop a person",
     "Builder tab: \"Add this frame\" makes the current frame a local model (or several frames taken from one "
     "viewpoint). For the selected local model, tick Ignore on a feature that should not be recognised "
     "(a person, a moved chair)."},
    {"Annotate local models",
     "Map tab: select a row, edit its name, notes and tags; every edit is saved in the map file at once and "
     "Ctrl+Z undoes it, also after a restart."},
    {"Localise a query",
     "Localise tab: \"Localise this frame\" (or a file). The ranked hypotheses list shows each one's local "
     "model, score and posterior; [ and ] step through them, and the 3-D view shows the query placed by the "
     "selected one with its matches."},
    {"When the answer is wrong",
     "When the recording has ground truth, the Localise tab marks the correct hypotheses and says at which "
     "rank the first correct one came, and which of the right local model's features did not match, and why."},
    {"Export",
     "Map tab, Export and save: glTF 2.0 (the map's segments, lines and cameras) or JSON; Save as writes a "
     "copy to edit a read-only map."},
    {"Tune", "Settings tab: every parameter with its range; changed ones are highlighted and results are "
     "recomputed."},
};

}  // namespace

void drawHelpOverlay(StudioModel& model) {
  if (!model.view().help_open) return;
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const ImVec2 size(std::min(display.x - 40.f, 820.f), std::min(display.y - 40.f, 640.f));
  ImGui::SetNextWindowPos(ImVec2((display.x - size.x) * 0.5f, (display.y - size.y) * 0.5f), ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::SetNextWindowFocus();
  ImGui::PushStyleColor(ImGuiCol_WindowBg, ImVec4(0.07f, 0.075f, 0.09f, 0.97f));
  constexpr ImGuiWindowFlags flags =
      ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoSavedSettings;
  if (ImGui::Begin("Help - Facet Studio", nullptr, flags)) {
    ImGui::TextWrapped(
        "Facet recognises a place from one RGB-D image by matching planar segments and 3-D lines against a map "
        "of local models. This studio builds and annotates such maps and shows why a query was, or was not, "
        "recognised.");
    sectionHeader("What do you want to do?");
    if (beginPropertyTable("tasks", 215.f)) {
      for (const Task& t : kTasks) propertyRow(t.title, t.steps);
      ImGui::EndTable();
    }
    sectionHeader("Keys");
    if (beginPropertyTable("keys", 215.f)) {
      for (const Shortcut& s : kShortcuts) propertyRow(s.keys, s.what);
      ImGui::EndTable();
    }
    ImGui::Spacing();
    if (button("Close", ImVec2(120, 0))) model.view().help_open = false;
    tooltip("Close the help (Esc or F1). It is always under F1 and \"? Help\" in the status bar.");
  }
  ImGui::End();
  ImGui::PopStyleColor();
}

}  // namespace facet::ui
