// The operator's edits of a map, as commands with undo and redo.
//
// An edit is built from the current map by one of the functions below (they
// only read the map and throw InputError for an impossible request: an id
// that is not there, an index out of range, an empty name). It is a list of
// ModelChange (the changed local models' states before and after), so undo
// is "write the before states back" for every kind of edit alike, and the
// map database stores both states in its edit log: undo and redo work
// across processes (the command line) as they do in the studio.
//
// MapEditor keeps an in-memory map and its database in step: an edit is
// committed (one transaction, marked with the time as an operator edit)
// before the in-memory map changes, so a failed write changes nothing.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/recognition/local_model.h"
#include "maps/map_database.h"

namespace facet::maps {

struct Edit {
  std::string kind;     // "add", "remove", "rename", "notes", "tag", "untag", "repose", "merge", "flag"
  std::string summary;  // one line for people
  std::vector<ModelChange> changes;
};

enum class FeatureKind { kSurface, kLine };

// Each returns the edit; none changes the map.
Edit addModel(const recognition::Map& map, recognition::LocalModel model);  // gets a new id (largest + 1)
Edit removeModel(const recognition::Map& map, int id);
Edit renameModel(const recognition::Map& map, int id, const std::string& name);
Edit setNotes(const recognition::Map& map, int id, const std::string& notes);
Edit addTags(const recognition::Map& map, int id, const std::vector<std::string>& tags);
Edit removeTags(const recognition::Map& map, int id, const std::vector<std::string>& tags);
Edit reposeModel(const recognition::Map& map, int id, const Eigen::Isometry3d& T_map_model);
// Fuses local model `other` into `keep` (in keep's frame, through their map
// poses; recognition::fuseLocalModels) and removes `other`. Tags are united,
// notes joined. The fused model keeps at most max_surfaces / max_lines.
Edit mergeModels(const recognition::Map& map, int keep, int other, int max_surfaces, int max_lines);
// Sets the flag and/or label (nullopt: unchanged) of the features `indices`
// of one local model, in one edit.
Edit flagFeatures(const recognition::Map& map, int id, FeatureKind kind, const std::vector<int>& indices,
                  std::optional<bool> ignored, std::optional<std::string> label);
// One feature.
Edit flagFeature(const recognition::Map& map, int id, FeatureKind kind, int index, std::optional<bool> ignored,
                 std::optional<std::string> label);

// Brings an in-memory map to the changes' `after` states: replaced in place,
// added at the end, removed. Throws std::logic_error when a change does not
// fit the map (a bug, not an input error).
void applyChanges(recognition::Map* map, const std::vector<ModelChange>& changes);

// Now as ISO 8601 UTC ("2026-12-18T14:20:05Z").
std::string utcNow();

class MapEditor {
 public:
  explicit MapEditor(MapDatabase db);
  const recognition::Map& map() const { return map_; }
  const MapDatabase& database() const { return db_; }
  // Stamps the after states with the time (LocalModel::edited_utc), commits
  // the edit, then applies it here. Throws InputError (read-only map, failed
  // write); the map is then unchanged.
  EditRecord apply(Edit edit);
  std::optional<EditRecord> undo();
  std::optional<EditRecord> redo();
  bool canUndo() const { return can_undo_; }
  bool canRedo() const { return can_redo_; }

 private:
  void refreshUndoState();
  MapDatabase db_;
  recognition::Map map_;
  bool can_undo_ = false, can_redo_ = false;
};

}  // namespace facet::maps
