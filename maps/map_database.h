// The map database (*.facetmap): one SQLite file in WAL mode holding a
// recognition::Map (local models, their features and descriptors, poses,
// the build parameters, the source recording and frames, a JPEG thumbnail
// per local model), the operator's annotations and the edit log that undo
// and redo walk. Like the databases of RTAB-Map and COLMAP, features live as
// checksummed blobs per local model; annotations live in their own columns
// and tables so that an edit rewrites only what it changed.
//
// Crash safety: every edit and every save is one SQLite transaction, so a
// killed process leaves the old or the new map, never a mix. A whole-map
// save to a new path (saveMapDatabase) writes PATH.tmp and renames it into
// place. On open the schema version is read (a newer one is refused, an
// older one migrated in one transaction) and the integrity is checked
// (PRAGMA quick_check plus each blob's CRC on load).
//
// Schema and blob layouts: see map_database_schema.h.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/recognition/local_model.h"

namespace facet::maps {

inline constexpr int kMapSchemaVersion = 1;

// One local model's state before and after an edit: no `before` means the
// edit added it, no `after` that it removed it.
struct ModelChange {
  int id = -1;
  std::optional<recognition::LocalModel> before, after;
};

// Map-level fields an edit may change (none of the edits does yet, but
// import and "save as" do, through replaceAll()).

// One entry of the edit log.
struct EditRecord {
  int64_t seq = 0;          // increasing
  std::string time_utc;     // ISO 8601 ("2026-12-18T14:20:00Z")
  std::string kind;         // "rename", "remove", "merge", ... (map_edit.h)
  std::string summary;      // one line for people ("renamed local model 3 to \"Kitchen\"")
  bool undone = false;      // undone and not yet redone (the redo stack)
  bool undoable = true;     // false: a whole-map replaceAll(), which undo stops at
};

enum class OpenMode {
  kReadWrite,  // read-only when the file has no write permission bit (readOnly() says so)
  kReadOnly,
};

class MapDatabase {
 public:
  // Creates PATH (which must not exist) holding `map`: written as PATH.tmp,
  // synced and renamed into place. Throws InputError(path, ...).
  static MapDatabase create(const std::filesystem::path& path, const recognition::Map& map);
  // Opens an existing map database: checks that it is one (the application
  // id), its schema version (newer: refused with the version named; older:
  // migrated, unless read-only) and its integrity. Throws InputError(path,
  // problem) and leaves the file untouched on any problem.
  static MapDatabase open(const std::filesystem::path& path, OpenMode mode = OpenMode::kReadWrite);

  MapDatabase(MapDatabase&&) noexcept;
  MapDatabase& operator=(MapDatabase&&) noexcept;
  ~MapDatabase();

  const std::filesystem::path& path() const;
  bool readOnly() const;
  int schemaVersion() const;  // of the file as opened (before any migration)

  // The whole map, every feature decoded and checked (a corrupt blob throws
  // InputError naming the local model).
  recognition::Map load() const;

  // One transaction: each change's `after` replaces (or inserts) the local
  // model with its id, a change without `after` deletes it; then an edit-log
  // entry (with both states, for undo) is appended and the redo stack (the
  // undone entries) is dropped. Returns the new entry. Throws on a read-only
  // map or a failed write (the database is then as before).
  EditRecord commitEdit(const std::string& kind, const std::string& summary, const std::vector<ModelChange>& changes);
  // Undo the newest entry that is not undone: its `before` states are
  // written back, the entry is marked undone. Returns the entry and, in
  // `applied`, the changes as applied (before/after swapped), so an
  // in-memory map can follow; nullopt when there is nothing to undo.
  std::optional<EditRecord> undo(std::vector<ModelChange>* applied = nullptr);
  // Redo the oldest undone entry.
  std::optional<EditRecord> redo(std::vector<ModelChange>* applied = nullptr);
  // The log, oldest first.
  std::vector<EditRecord> history() const;

  // Replaces the whole content with `map` in one transaction (the edit log
  // is kept and gets an entry of kind `kind`).
  void replaceAll(const recognition::Map& map, const std::string& kind = "save", const std::string& summary = "saved the whole map");

  // PRAGMA integrity_check plus every blob's checksum; "" when all is well,
  // else the first problem.
  std::string integrityProblem() const;

  // Bytes of the file (and its WAL) and per local model, for reports.
  struct SizeReport {
    uint64_t file_bytes = 0;
    uint64_t feature_bytes = 0, thumbnail_bytes = 0, annotation_bytes = 0, log_bytes = 0;
    size_t models = 0;
  };
  SizeReport sizeReport() const;

 private:
  struct Impl;
  explicit MapDatabase(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Writes `map` as a new database at PATH.tmp, syncs it and renames it over
// PATH (an existing map there is replaced only once the new one is complete).
void saveMapDatabase(const recognition::Map& map, const std::filesystem::path& path);
// Opens read-only and loads.
recognition::Map loadMapDatabase(const std::filesystem::path& path);

// Any map file Facet reads: a map database, or the earlier binary FACETMAP
// format (maps/map_file.h), told apart by their first bytes.
recognition::Map loadAnyMap(const std::filesystem::path& path);

}  // namespace facet::maps
