// Where the studio's clickable widgets were drawn in the last UI frame, by
// name, so a script (ui/studio_script.h) can say `click "Map/Undo"` instead
// of pixel coordinates that break whenever the layout moves.
//
// Panels draw their buttons, tabs and checkboxes through the wrappers of
// ui/panels/widgets.h, which call noteScriptTarget() after the widget. A
// target's name is "<window title>/<label>" with ImGui's "##id" suffix
// removed (a label that is only "##id" is named by the id); a label shared
// by two widgets of one window keeps the first (each is also named by its
// full label, "Window/Replace##empty").
#pragma once

#include <imgui.h>

#include <string>
#include <vector>

namespace facet::ui {

struct ScriptTarget {
  std::string name;  // "Map/Undo"
  ImVec2 min, max;   // display coordinates
  ImVec2 center() const { return ImVec2((min.x + max.x) * 0.5f, (min.y + max.y) * 0.5f); }
};

// Records ImGui's last item under the current window's name.
void noteScriptTarget(const char* label);
// The targets noted since the last beginScriptTargetFrame(); the studio
// calls it at the start of each UI frame (after keeping the previous list).
void beginScriptTargetFrame();
const std::vector<ScriptTarget>& scriptTargets();  // the previous complete frame's
// Exact "Window/label" first; else a unique label (any window); nullptr if none.
const ScriptTarget* findScriptTarget(const std::string& name);

}  // namespace facet::ui
