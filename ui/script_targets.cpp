#include "ui/script_targets.h"

#include <imgui_internal.h>

#include <unordered_set>

namespace facet::ui {

namespace {
std::vector<ScriptTarget> g_current, g_previous;
// The names in g_current: every widget of every frame is noted, so the
// duplicate check must not scan the list.
std::unordered_set<std::string> g_current_names;

// "Save as##map" -> "Save as"; a hidden label ("##out") is named by its id ("out").
std::string visibleLabel(const char* label) {
  std::string s(label);
  const size_t hash = s.find("##");
  if (hash == std::string::npos) return s;
  if (hash == 0) return s.substr(2);
  s.erase(hash);
  return s;
}
}  // namespace

void noteScriptTarget(const char* label) {
  const ImGuiWindow* window = ImGui::GetCurrentWindowRead();
  if (!window) return;
  // Child windows are named "Parent/child_XXXX": targets belong to the top window.
  const ImGuiWindow* root = window->RootWindow ? window->RootWindow : window;
  // A combo's or a menu's popup belongs to the panel that opened it, so its
  // items are "3-D view/Map", not "Combo_00/Map".
  while ((root->Flags & ImGuiWindowFlags_Popup) && root->ParentWindow)
    root = root->ParentWindow->RootWindow ? root->ParentWindow->RootWindow : root->ParentWindow;
  std::string name = root->Name;
  if (name.rfind("##", 0) == 0) name.erase(0, 2);  // "##left tabs" -> "left tabs"
  const std::string window_name = visibleLabel(name.c_str());
  auto add = [&](std::string target) {
    if (!g_current_names.insert(target).second) return;  // the first widget of a name keeps it
    g_current.push_back({std::move(target), ImGui::GetItemRectMin(), ImGui::GetItemRectMax()});
  };
  add(window_name + "/" + visibleLabel(label));
  // "Save as##map" is also "Map/Save as##map": two widgets that show the same
  // text stay apart by their ids.
  const std::string full(label);
  if (full.find("##") != std::string::npos && full.rfind("##", 0) != 0) add(window_name + "/" + full);
}

void beginScriptTargetFrame() {
  g_previous.swap(g_current);
  g_current.clear();
  g_current_names.clear();
}

const std::vector<ScriptTarget>& scriptTargets() { return g_previous; }

const ScriptTarget* findScriptTarget(const std::string& name) {
  for (const ScriptTarget& t : g_previous)
    if (t.name == name) return &t;
  const ScriptTarget* found = nullptr;
  for (const ScriptTarget& t : g_previous) {
    const size_t slash = t.name.find('/');
    if (slash != std::string::npos && t.name.compare(slash + 1, std::string::npos, name) == 0) {
      if (found) return nullptr;  // ambiguous: say the window
      found = &t;
    }
  }
  return found;
}

}  // namespace facet::ui
