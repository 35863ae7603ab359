// Small ImGui helpers the panels share: key/value rows, error text, and the
// colours of the studio's theme. Header-only; ImGui must be set up.
#pragma once

#include <imgui.h>
#include <imgui_stdlib.h>

#include <string>
#include <utility>

#include "ui/script_targets.h"

namespace facet::ui {

// Theme colours (also used to draw the 3-D view's background and overlays).
inline ImVec4 errorColor() { return ImVec4(1.00f, 0.36f, 0.33f, 1.f); }
inline ImVec4 dimTextColor() { return ImVec4(0.60f, 0.63f, 0.68f, 1.f); }
inline ImVec4 accentColor() { return ImVec4(1.00f, 0.78f, 0.16f, 1.f); }

// The studio tiles its panels itself (ImGui 1.86 has no docking) and re-tiles
// them when the window size changes, so panels are not moved or resized by hand.
constexpr ImGuiWindowFlags kTiledPanelFlags = ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoMove |
                                              ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoSavedSettings |
                                              ImGuiWindowFlags_NoBringToFrontOnFocus;
// Panels shown under a tab strip: the tab already names them, so no title bar.
constexpr ImGuiWindowFlags kTabbedPanelFlags = kTiledPanelFlags | ImGuiWindowFlags_NoTitleBar;

// A two-column "label  value" table; call row() between begin and end.
inline bool beginPropertyTable(const char* id, float label_width_px) {
  if (!ImGui::BeginTable(id, 2, ImGuiTableFlags_SizingFixedFit)) return false;
  ImGui::TableSetupColumn("label", ImGuiTableColumnFlags_WidthFixed, label_width_px);
  ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch);
  return true;
}

inline void propertyRow(const char* label, const std::string& value) {
  ImGui::TableNextRow();
  ImGui::TableSetColumnIndex(0);
  ImGui::TextColored(dimTextColor(), "%s", label);
  ImGui::TableSetColumnIndex(1);
  ImGui::TextWrapped("%s", value.c_str());
}

inline void errorText(const std::string& message) {
  ImGui::PushStyleColor(ImGuiCol_Text, errorColor());
  ImGui::TextWrapped("%s", message.c_str());
  ImGui::PopStyleColor();
}

// Widgets a script can click by name (ui/script_targets.h). Use these for
// every button, checkbox, tab and selectable an operator would click.
inline bool button(const char* label, const ImVec2& size = ImVec2(0, 0)) {
  const bool pressed = ImGui::Button(label, size);
  noteScriptTarget(label);
  return pressed;
}
inline bool smallButton(const char* label) {
  const bool pressed = ImGui::SmallButton(label);
  noteScriptTarget(label);
  return pressed;
}
inline bool checkbox(const char* label, bool* value) {
  const bool changed = ImGui::Checkbox(label, value);
  noteScriptTarget(label);
  return changed;
}
inline bool selectable(const char* label, bool selected, ImGuiSelectableFlags flags = 0,
                       const ImVec2& size = ImVec2(0, 0)) {
  const bool pressed = ImGui::Selectable(label, selected, flags, size);
  noteScriptTarget(label);
  return pressed;
}
inline bool beginTabItem(const char* label, bool* open = nullptr, ImGuiTabItemFlags flags = 0) {
  const bool visible = ImGui::BeginTabItem(label, open, flags);
  noteScriptTarget(label);
  return visible;
}
// Text fields: a script clicks them by name ("Builder/out" for "##out") to
// focus them, then types.
inline bool inputText(const char* label, std::string* text, ImGuiInputTextFlags flags = 0) {
  const bool changed = ImGui::InputText(label, text, flags);
  noteScriptTarget(label);
  return changed;
}
inline bool inputTextWithHint(const char* label, const char* hint, std::string* text, ImGuiInputTextFlags flags = 0) {
  const bool changed = ImGui::InputTextWithHint(label, hint, text, flags);
  noteScriptTarget(label);
  return changed;
}
inline bool inputTextMultiline(const char* label, std::string* text, const ImVec2& size = ImVec2(0, 0),
                               ImGuiInputTextFlags flags = 0) {
  const bool changed = ImGui::InputTextMultiline(label, text, size, flags);
  noteScriptTarget(label);
  return changed;
}
// Number fields (ImGui's own arguments after the label).
template <class... Args>
bool inputInt(const char* label, Args&&... args) {
  const bool changed = ImGui::InputInt(label, std::forward<Args>(args)...);
  noteScriptTarget(label);
  return changed;
}
template <class... Args>
bool inputInt2(const char* label, Args&&... args) {
  const bool changed = ImGui::InputInt2(label, std::forward<Args>(args)...);
  noteScriptTarget(label);
  return changed;
}
template <class... Args>
bool inputDouble(const char* label, Args&&... args) {
  const bool changed = ImGui::InputDouble(label, std::forward<Args>(args)...);
  noteScriptTarget(label);
  return changed;
}
template <class... Args>
bool inputFloat(const char* label, Args&&... args) {
  const bool changed = ImGui::InputFloat(label, std::forward<Args>(args)...);
  noteScriptTarget(label);
  return changed;
}
inline bool beginCombo(const char* label, const char* preview, ImGuiComboFlags flags = 0) {
  const bool open = ImGui::BeginCombo(label, preview, flags);
  noteScriptTarget(label);
  return open;
}
inline bool collapsingHeader(const char* label, ImGuiTreeNodeFlags flags = 0) {
  const bool open = ImGui::CollapsingHeader(label, flags);
  noteScriptTarget(label);
  return open;
}
// A tooltip on the last item while it is hovered, also when it is disabled
// (a greyed-out Undo should still say why).
inline void tooltip(const char* text) {
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) ImGui::SetTooltip("%s", text);
}

inline void sectionHeader(const char* title) {
  ImGui::Spacing();
  ImGui::TextColored(accentColor(), "%s", title);
  ImGui::Separator();
}

}  // namespace facet::ui
