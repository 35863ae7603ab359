// The map being edited in Facet Studio, as a plain model: the open map
// database (a maps::MapEditor, so every edit is committed to the file and
// can be undone, across processes too), the selected local model, the list
// filter and the one-line message of the last command.
//
// The map panel changes it only through the commands below. They never
// throw: a refused or failed command leaves the map as it was and says why
// in lastMessage() (lastFailed() is then true). No ImGui and no GL here.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/recognition/local_model.h"
#include "maps/map_edit.h"

namespace facet::ui {

class StudioMap {
 public:
  StudioMap();
  ~StudioMap();
  StudioMap(StudioMap&&) noexcept;
  StudioMap& operator=(StudioMap&&) noexcept;

  // --- commands -----------------------------------------------------------
  // Opens a map database. On failure the previous map (and selection) stays
  // open and the message says why; returns false.
  bool openMap(const std::filesystem::path& path);
  void closeMap();
  // -1 clears the selection; an id the map does not have is refused.
  bool selectModel(int id);
  void setFilter(const std::string& text);

  // Edits, each one maps::MapEditor::apply (one transaction, undoable).
  bool rename(int id, const std::string& name);
  bool remove(int id);
  // Fuses `other` into `keep` with the map's own per-model feature limits.
  bool merge(int keep, int other);
  bool repose(int id, const Eigen::Isometry3d& T_map_model);
  bool setNotes(int id, const std::string& notes);
  bool addTag(int id, const std::string& tag);
  bool removeTag(int id, const std::string& tag);
  bool undo();
  bool redo();
  // Adds a local model built by the builder (it gets a new id, largest + 1,
  // and becomes the selection); its camera must be the map's (the caller
  // checks: a LocalModel does not carry one).
  bool addModel(recognition::LocalModel model);
  // The operator's flags of features of local model `id`: an ignored
  // surface or line takes no part in recognition; a label is free text.
  // One undoable edit each.
  bool setFeatureIgnored(int id, maps::FeatureKind kind, const std::vector<int>& indices, bool ignored);
  bool setFeatureLabel(int id, maps::FeatureKind kind, int index, const std::string& label);

  // Writes the current map elsewhere (atomically: PATH.tmp renamed into
  // place); the open map is unchanged. saveAs then continues on the copy,
  // with its own (empty) edit history: the way to edit a read-only map.
  bool exportGltf(const std::filesystem::path& path);
  bool exportJson(const std::filesystem::path& path);
  bool saveAs(const std::filesystem::path& path);
  // Writes `map` as a new map database at `path` (atomically: PATH.tmp
  // renamed into place) and opens it. An existing file is refused unless
  // `replace`; the open map itself never is. On failure the previous map
  // stays open.
  bool createMap(const std::filesystem::path& path, const recognition::Map& map, bool replace = false);

  // --- queries ------------------------------------------------------------
  bool hasMap() const { return editor_ != nullptr; }
  const recognition::Map* map() const;
  std::filesystem::path path() const;  // of the open map ("" without one)
  const std::filesystem::path& requestedPath() const { return requested_path_; }
  bool readOnly() const;
  bool canUndo() const;
  bool canRedo() const;
  int selectedId() const { return selected_id_; }
  const recognition::LocalModel* selected() const;
  const std::string& filter() const { return filter_; }
  // Ids of the local models matching the filter (case-insensitive substring
  // of the name, the id, a tag or the notes), in map order.
  std::vector<int> filteredModels() const;
  // One line: the last edit's summary, what undo/redo did, or an error.
  const std::string& lastMessage() const { return message_; }
  bool lastFailed() const { return failed_; }
  // Changes whenever map() changes (open, edit, undo, redo), so a panel can
  // refill its edit fields only then.
  uint64_t version() const { return version_; }
  // Changes only when another map database is opened (open, save as,
  // create, close), not on edits: the studio applies a newly opened map's
  // build parameters then (StudioModel::sync).
  uint64_t openedVersion() const { return opened_version_; }

 private:
  template <class BuildEdit>
  bool edit(BuildEdit build);
  bool fail(const std::string& message);
  void succeed(const std::string& message);
  void afterMapChange();

  std::unique_ptr<maps::MapEditor> editor_;
  std::filesystem::path requested_path_;
  std::string filter_, message_;
  bool failed_ = false;
  int selected_id_ = -1;
  uint64_t version_ = 0;
  uint64_t opened_version_ = 0;
};

}  // namespace facet::ui
