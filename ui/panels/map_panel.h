// The "Map" panel: the map editor. A path field (Enter or Open opens a map
// database); then the file, its model count and a read-only badge, undo and
// redo with the last command's one-line message, a filter box and the table
// of local models; for the selected one its name, notes, tags and pose, and
// Delete (confirmed) and Merge; last, export (glTF, JSON) and Save as.
//
// Every change goes through StudioMap's commands (ui/studio_map.h), so it
// is committed to the file and undoable; the panel keeps only the text
// being typed, refilled from the model when the selection or the map changes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "ui/studio_model.h"

namespace facet::ui {

class MapPanel {
 public:
  // Draws the panel as an ImGui window (position and size set by the caller).
  void draw(StudioModel& model);

 private:
  void syncFields(const StudioMap& map);
  void drawModelTable(StudioMap& map);
  void drawSelected(StudioMap& map);
  void drawExport(StudioMap& map);

  bool initialized_ = false;
  std::string path_, filter_;
  // The selected model's fields as typed, and what they were filled from.
  std::string name_, notes_, new_tag_;
  double translation_m_[3] = {0, 0, 0};
  int merge_target_id_ = -1;
  int synced_id_ = -2;
  uint64_t synced_version_ = 0;
  // Export targets, defaulted next to the map when another map is opened.
  std::string gltf_path_, json_path_, save_path_;
  std::filesystem::path defaults_for_;
};

}  // namespace facet::ui
