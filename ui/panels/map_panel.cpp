#include "ui/panels/map_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cstdio>
#include <functional>

#include "ui/panels/widgets.h"

namespace facet::ui {

namespace fs = std::filesystem;

namespace {

std::string joinedTags(const recognition::LocalModel& m) {
  std::string s;
  for (const std::string& t : m.tags) s += (s.empty() ? "" : ", ") + t;
  return s;
}

std::string modelLabel(const recognition::LocalModel& m) { return std::to_string(m.id) + "  " + m.name; }

// Keeps the panel usable from the first frame (no map: the hint text).
void drawHint() {
  ImGui::PushStyleColor(ImGuiCol_Text, dimTextColor());
  ImGui::TextWrapped(
      "Type the path of a map database (.facetmap, made by `facet map build`) and press Enter.");
  ImGui::PopStyleColor();
}

}  // namespace

void MapPanel::syncFields(const StudioMap& map) {
  // Refill what the user types only when the selection or the map changed:
  // refilling every frame would overwrite text being typed.
  if (synced_id_ == map.selectedId() && synced_version_ == map.version()) return;
  synced_id_ = map.selectedId();
  synced_version_ = map.version();
  const recognition::LocalModel* m = map.selected();
  name_ = m ? m->name : "";
  notes_ = m ? m->notes : "";
  new_tag_.clear();
  for (int i = 0; i < 3; ++i) translation_m_[i] = m ? m->T_map_model.translation()[i] : 0.0;
  if (!m || merge_target_id_ == m->id || map.map()->indexOf(merge_target_id_) < 0) merge_target_id_ = -1;
  if (map.path() != defaults_for_) {
    defaults_for_ = map.path();
    fs::path base = defaults_for_;
    base.replace_extension();
    gltf_path_ = base.string() + ".gltf";
    json_path_ = base.string() + ".json";
    save_path_ = base.string() + "-copy.facetmap";
  }
}

void MapPanel::drawModelTable(StudioMap& map) {
  const recognition::Map& m = *map.map();
  const std::vector<int> ids = map.filteredModels();
  const float row_h = ImGui::GetTextLineHeightWithSpacing() + 2.f;
  // Room for up to 8 rows; a longer list scrolls inside the table, so the
  // selected model's fields stay in view below it.
  const float height = row_h * float(std::clamp<size_t>(ids.size(), 1, 8) + 1) + 6.f;
  const ImGuiTableFlags flags = ImGuiTableFlags_ScrollY | ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersOuter |
                                ImGuiTableFlags_SizingFixedFit;
  if (!ImGui::BeginTable("##models", 6, flags, ImVec2(0, height))) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("Id", ImGuiTableColumnFlags_WidthFixed);
  ImGui::TableSetupColumn("Name", ImGuiTableColumnFlags_WidthStretch, 2.f);
  ImGui::TableSetupColumn("Surf", ImGuiTableColumnFlags_WidthFixed);
  ImGui::TableSetupColumn("Lines", ImGuiTableColumnFlags_WidthFixed);
  ImGui::TableSetupColumn("Tags", ImGuiTableColumnFlags_WidthStretch, 1.f);
  ImGui::TableSetupColumn("*", ImGuiTableColumnFlags_WidthFixed);
  ImGui::TableHeadersRow();
  for (const int id : ids) {
    const recognition::LocalModel& lm = m.models[size_t(m.indexOf(id))];
    ImGui::PushID(id);
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    const bool selected = id == map.selectedId();
    // The id cell's selectable spans the row, so a click anywhere selects it.
    if (selectable(std::to_string(id).c_str(), selected, ImGuiSelectableFlags_SpanAllColumns))
      map.selectModel(selected ? -1 : id);
    if (!lm.edited_utc.empty() || !lm.notes.empty())
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("%s%s%s", lm.edited_utc.empty() ? "" : ("edited " + lm.edited_utc).c_str(),
                          lm.edited_utc.empty() || lm.notes.empty() ? "" : "\n", lm.notes.c_str());
    ImGui::TableSetColumnIndex(1);
    ImGui::TextUnformatted(lm.name.c_str());
    ImGui::TableSetColumnIndex(2);
    ImGui::Text("%zu", lm.surfaces.size());
    ImGui::TableSetColumnIndex(3);
    ImGui::Text("%zu", lm.lines.size());
    ImGui::TableSetColumnIndex(4);
    ImGui::TextColored(dimTextColor(), "%s", joinedTags(lm).c_str());
    ImGui::TableSetColumnIndex(5);
    if (!lm.edited_utc.empty()) ImGui::TextColored(accentColor(), "*");
    ImGui::PopID();
  }
  ImGui::EndTable();
  if (ids.empty()) ImGui::TextColored(dimTextColor(), "no local model matches \"%s\"", map.filter().c_str());
}

void MapPanel::drawSelected(StudioMap& map) {
  const recognition::LocalModel* sel = map.selected();
  if (!sel) {
    ImGui::TextColored(dimTextColor(), "Select a local model to edit it.");
    return;
  }
  const int id = sel->id;
  // An edit replaces or removes models, which would leave `sel` dangling for
  // the widgets after it: the buttons only choose the command, run at the end.
  std::function<void()> command;
  char title[96];
  std::snprintf(title, sizeof title, "Local model %d", id);
  sectionHeader(title);
  ImGui::BeginDisabled(map.readOnly());
  const float label_w = ImGui::CalcTextSize("Notes").x + 14.f;

  ImGui::AlignTextToFramePadding();
  ImGui::TextColored(dimTextColor(), "Name");
  ImGui::SameLine(label_w);
  ImGui::SetNextItemWidth(-1);
  if (inputText("##name", &name_, ImGuiInputTextFlags_EnterReturnsTrue))
    command = [&map, id, this] { map.rename(id, name_); };
  tooltip("Enter renames the local model (undoable)");

  ImGui::TextColored(dimTextColor(), "Notes");
  inputTextMultiline("##notes", &notes_, ImVec2(-1, ImGui::GetTextLineHeight() * 3.2f));
  const bool notes_changed = notes_ != sel->notes;
  ImGui::BeginDisabled(!notes_changed);
  if (button("Save notes")) command = [&map, id, this] { map.setNotes(id, notes_); };
  tooltip("Store the notes in the map (undoable)");
  ImGui::EndDisabled();

  ImGui::AlignTextToFramePadding();
  ImGui::TextColored(dimTextColor(), "Tags");
  ImGui::SameLine(label_w);
  for (const std::string& tag : sel->tags) {
    ImGui::PushID(tag.c_str());
    if (button((tag + "  x").c_str())) command = [&map, id, tag] { map.removeTag(id, tag); };
    tooltip("Remove this tag (undoable)");
    ImGui::PopID();
    ImGui::SameLine();
  }
  ImGui::SetNextItemWidth(std::max(60.f, ImGui::GetContentRegionAvail().x));
  if (inputTextWithHint("##newtag", "add tag", &new_tag_, ImGuiInputTextFlags_EnterReturnsTrue) &&
      !new_tag_.empty()) {
    command = [&map, id, this] {
      if (map.addTag(id, new_tag_)) new_tag_.clear();
    };
  }
  tooltip("Type a tag and press Enter");

  ImGui::AlignTextToFramePadding();
  ImGui::TextColored(dimTextColor(), "t (m)");
  ImGui::SameLine(label_w);
  const float set_w = ImGui::CalcTextSize("Set pose").x + 2 * ImGui::GetStyle().FramePadding.x;
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x - set_w - ImGui::GetStyle().ItemSpacing.x);
  ImGui::InputScalarN("##t", ImGuiDataType_Double, translation_m_, 3, nullptr, nullptr, "%.3f");
  tooltip("The local model's position in the map frame (metres); its rotation is kept");
  ImGui::SameLine();
  if (button("Set pose")) {
    Eigen::Isometry3d T = sel->T_map_model;
    T.translation() = Eigen::Vector3d(translation_m_[0], translation_m_[1], translation_m_[2]);
    command = [&map, id, T] { map.repose(id, T); };
  }
  tooltip("Re-pose the local model in the map (undoable)");

  // Merge: this model is fused into the chosen one, which keeps its id and frame.
  const recognition::Map& m = *map.map();
  const int target_k = m.indexOf(merge_target_id_);
  const std::string preview = target_k < 0 ? "Merge into..." : modelLabel(m.models[size_t(target_k)]);
  const float merge_w = ImGui::CalcTextSize("Merge").x + 2 * ImGui::GetStyle().FramePadding.x;
  const float delete_w = ImGui::CalcTextSize("Delete").x + 2 * ImGui::GetStyle().FramePadding.x;
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x - merge_w - delete_w -
                          2 * ImGui::GetStyle().ItemSpacing.x);
  if (beginCombo("##merge", preview.c_str())) {
    for (const recognition::LocalModel& other : m.models) {
      if (other.id == id) continue;
      if (selectable(modelLabel(other).c_str(), other.id == merge_target_id_)) merge_target_id_ = other.id;
    }
    ImGui::EndCombo();
  }
  tooltip("The local model to merge this one into");
  ImGui::SameLine();
  ImGui::BeginDisabled(target_k < 0);
  if (button("Merge")) command = [&map, id, keep = merge_target_id_] { map.merge(keep, id); };
  tooltip("Fuse this local model into the chosen one (in its frame) and remove this one (undoable)");
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (button("Delete")) ImGui::OpenPopup("Delete local model?");
  tooltip("Remove this local model from the map (asks first; undoable)");
  ImGui::EndDisabled();  // read-only

  if (ImGui::BeginPopupModal("Delete local model?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("Remove local model %d \"%s\" from the map?", id, sel->name.c_str());
    ImGui::TextColored(dimTextColor(), "Undo brings it back.");
    if (button("Delete", ImVec2(100, 0))) {
      command = [&map, id] { map.remove(id); };
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (button("Cancel", ImVec2(100, 0))) ImGui::CloseCurrentPopup();
    ImGui::SetItemDefaultFocus();
    ImGui::EndPopup();
  }
  if (command) command();
}

void MapPanel::drawExport(StudioMap& map) {
  if (!collapsingHeader("Export and save", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const float button_w = ImGui::CalcTextSize("Export glTF").x + 2 * ImGui::GetStyle().FramePadding.x;
  const float field_w = ImGui::GetContentRegionAvail().x - button_w - ImGui::GetStyle().ItemSpacing.x;
  ImGui::SetNextItemWidth(field_w);
  inputText("##gltf", &gltf_path_);
  ImGui::SameLine();
  if (button("Export glTF", ImVec2(button_w, 0))) map.exportGltf(gltf_path_);
  tooltip("Write every local model as glTF 2.0 (.gltf, or .glb for one binary file)");
  ImGui::SetNextItemWidth(field_w);
  inputText("##json", &json_path_);
  ImGui::SameLine();
  if (button("Export JSON", ImVec2(button_w, 0))) map.exportJson(json_path_);
  tooltip("Write the whole map as the lossless JSON interchange form");
  ImGui::SetNextItemWidth(field_w);
  inputText("##saveas", &save_path_);
  ImGui::SameLine();
  if (button("Save as", ImVec2(button_w, 0))) map.saveAs(save_path_);
  tooltip("Write a copy of the map (atomically) and continue editing the copy.\n"
          "Edits are saved as they are made; this is for a copy, or an editable one of a read-only map.");
}

void MapPanel::draw(StudioModel& model) {
  StudioMap& map = model.map();
  if (!initialized_) {
    initialized_ = true;
    path_ = map.requestedPath().string();
    filter_ = map.filter();
  }
  if (!ImGui::Begin("Map", nullptr, kTabbedPanelFlags)) {
    ImGui::End();
    return;
  }
  const float open_w = ImGui::CalcTextSize("Open").x + 2 * ImGui::GetStyle().FramePadding.x;
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x - open_w - ImGui::GetStyle().ItemSpacing.x);
  bool open = inputTextWithHint("##mappath", "/path/to/map.facetmap", &path_,
                                       ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  open |= button("Open");
  tooltip("Open the map database (edits are committed to it as they are made)");
  if (open) map.openMap(path_);

  if (!map.hasMap()) {
    if (map.lastFailed())
      errorText(map.lastMessage());
    else
      drawHint();
    ImGui::End();
    return;
  }
  syncFields(map);

  // The file, its size and whether it can be edited.
  ImGui::TextUnformatted(map.path().filename().string().c_str());
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", map.path().string().c_str());
  ImGui::SameLine();
  ImGui::TextColored(dimTextColor(), "%zu local models", map.map()->models.size());
  if (map.readOnly()) {
    ImGui::SameLine();
    ImGui::TextColored(errorColor(), "[read-only]");
    tooltip("The file is write-protected (or opened read-only): edits are refused. Save as writes an editable copy.");
  }

  // Undo / redo and what the last command did, above the list so they stay
  // in view when the panel scrolls.
  ImGui::BeginDisabled(!map.canUndo());
  if (button("Undo")) map.undo();
  tooltip("Undo the last edit (Ctrl+Z); the map file follows");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!map.canRedo());
  if (button("Redo")) map.redo();
  tooltip("Redo the last undone edit (Ctrl+Y or Ctrl+Shift+Z)");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(-1);
  if (inputTextWithHint("##filter", "filter: name, id, tag, notes", &filter_)) map.setFilter(filter_);
  tooltip("Show only local models whose name, id, tags or notes contain this (any case)");
  if (!map.lastMessage().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, map.lastFailed() ? errorColor() : dimTextColor());
    ImGui::TextWrapped("%s", map.lastMessage().c_str());
    ImGui::PopStyleColor();
  }

  drawModelTable(map);
  drawSelected(map);
  ImGui::Spacing();
  drawExport(map);
  ImGui::End();
}

}  // namespace facet::ui
