// The map database's schema (maps/map_database.h), version 1.
//
// File: SQLite 3, WAL journal (PRAGMA journal_mode=WAL, kept in the file),
// every connection with synchronous=FULL (a committed edit survives a power
// cut) and foreign_keys=ON (deleting a local model deletes its rows below).
//   PRAGMA application_id = kApplicationId ("FCTM"): tells a Facet map from
//     any other SQLite file.
//   PRAGMA user_version = the schema version (kMapSchemaVersion).
//
// Tables (every double is stored bit-exactly: numbers in columns declared
// without a type, so that SQLite's REAL affinity cannot turn -0.0 into the
// integer 0; the CHECKs keep them REAL):
//
//   map_info           one row (singleton = 1): the map as a whole
//     camera_width, camera_height   INTEGER, pixels of the depth camera
//     camera_fx, _fy, _cx, _cy      REAL, pixels
//     descriptor                    TEXT, the histograms' descriptor ("" = none)
//     source                        TEXT, the recording the map was built from
//     poses_known                   INTEGER 0/1 (Map::poses_known)
//     created_utc                   TEXT, ISO 8601 UTC, when the file was first written
//     facet_version                 TEXT, the Facet that last wrote the whole map
//   parameter          Map::params in order
//     position INTEGER PK, name TEXT UNIQUE, value REAL
//   local_model        one row per LocalModel
//     id            INTEGER PK (LocalModel::id, >= 0, stable)
//     position      INTEGER UNIQUE: the order of Map::models (load() sorts by it;
//                   not contiguous after removals)
//     name, notes, edited_utc   TEXT
//     T_map_model   BLOB, 96 bytes: pose, 12 f64 little-endian, [R | t] row-major
//     gravity       BLOB, 24 bytes: 3 f64 little-endian (model frame; zero = unknown)
//     features      BLOB: encodeModelFeatures() (map_file.h): u32 K surfaces, u32 L
//                   lines as in the FACETMAP v2 record, without the flags
//     features_crc  INTEGER: CRC-32 (zlib's) of `features`, checked on every decode
//     thumbnail_jpeg BLOB (empty: none), thumbnail_crc INTEGER: its CRC-32
//   source_frame       LocalModel::source_frames / T_model_source
//     model_id, position (PK), frame TEXT, T_model_source BLOB (96 bytes, as above)
//   tag                LocalModel::tags in order
//     model_id, position (PK), tag TEXT
//   feature_annotation the operator's flags, one row per flagged feature only
//     model_id, kind ('surface' | 'line'), feature_index (PK: the three),
//     ignored INTEGER 0/1, label TEXT
//   edit_log           the history undo and redo walk
//     seq INTEGER PK AUTOINCREMENT (increasing, never reused: an entry
//       dropped from the redo stack keeps its number), time_utc TEXT, kind TEXT, summary TEXT,
//     undone INTEGER 0/1 (1: on the redo stack),
//     undoable INTEGER 0/1 (0: a whole-map replaceAll(); undo stops there)
//   edit_change        the local models one log entry changed
//     seq (-> edit_log), position (PK: the two; the order of the changes),
//     model_id INTEGER, model_position INTEGER (its local_model.position),
//     before, after BLOB or NULL: encodeLocalModel() (the FACETMAP v2 record;
//       NULL before: the edit added it, NULL after: removed it),
//     before_crc, after_crc INTEGER: their CRC-32,
//     shared_heavy INTEGER 0/1: 1 when the edit left the heavy parts alone
//       (every surface's outline, free-space samples and histogram, and the
//       thumbnail: ~90 % of a record) and both records were written without
//       them. Undo and redo are last-in-first-out, so when an entry is walked
//       the stored local model is in the entry's before (redo) or after
//       (undo) state: its heavy parts are the ones the records lack. An
//       annotation edit so logs ~15 KB instead of ~200 KB.
//
// Migrations: opening read-write a file of an older schema version runs
// the steps of migrations() from its version up, in one transaction with the
// new user_version (all or nothing). Opening read-only copies the file into
// memory and upgrades the copy (the file is not touched). A newer version is
// refused and the file left untouched.
//   Version 1 (the first): no migrations yet.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

struct sqlite3;

namespace facet::maps::schema {

// "FCTM" as a big-endian 32-bit integer.
inline constexpr int32_t kApplicationId = 0x4643544D;

// The tables of the current version (executed on an empty database).
inline constexpr const char* kCreateSql = R"sql(
CREATE TABLE map_info(
  singleton INTEGER PRIMARY KEY CHECK (singleton = 1),
  camera_width INTEGER NOT NULL, camera_height INTEGER NOT NULL,
  camera_fx NOT NULL CHECK (typeof(camera_fx) = 'real'), camera_fy NOT NULL CHECK (typeof(camera_fy) = 'real'),
  camera_cx NOT NULL CHECK (typeof(camera_cx) = 'real'), camera_cy NOT NULL CHECK (typeof(camera_cy) = 'real'),
  descriptor TEXT NOT NULL, source TEXT NOT NULL,
  poses_known INTEGER NOT NULL CHECK (poses_known IN (0, 1)),
  created_utc TEXT NOT NULL, facet_version TEXT NOT NULL);
CREATE TABLE parameter(
  position INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE,
  value NOT NULL CHECK (typeof(value) = 'real'));
CREATE TABLE local_model(
  id INTEGER PRIMARY KEY CHECK (id >= 0),
  position INTEGER NOT NULL UNIQUE,
  name TEXT NOT NULL,
  T_map_model BLOB NOT NULL CHECK (length(T_map_model) = 96),
  gravity BLOB NOT NULL CHECK (length(gravity) = 24),
  notes TEXT NOT NULL, edited_utc TEXT NOT NULL,
  features BLOB NOT NULL, features_crc INTEGER NOT NULL,
  thumbnail_jpeg BLOB NOT NULL, thumbnail_crc INTEGER NOT NULL);
CREATE TABLE source_frame(
  model_id INTEGER NOT NULL REFERENCES local_model(id) ON DELETE CASCADE,
  position INTEGER NOT NULL, frame TEXT NOT NULL,
  T_model_source BLOB NOT NULL CHECK (length(T_model_source) = 96),
  PRIMARY KEY (model_id, position)) WITHOUT ROWID;
CREATE TABLE tag(
  model_id INTEGER NOT NULL REFERENCES local_model(id) ON DELETE CASCADE,
  position INTEGER NOT NULL, tag TEXT NOT NULL,
  PRIMARY KEY (model_id, position)) WITHOUT ROWID;
CREATE TABLE feature_annotation(
  model_id INTEGER NOT NULL REFERENCES local_model(id) ON DELETE CASCADE,
  kind TEXT NOT NULL CHECK (kind IN ('surface', 'line')),
  feature_index INTEGER NOT NULL CHECK (feature_index >= 0),
  ignored INTEGER NOT NULL CHECK (ignored IN (0, 1)), label TEXT NOT NULL,
  PRIMARY KEY (model_id, kind, feature_index)) WITHOUT ROWID;
CREATE TABLE edit_log(
  seq INTEGER PRIMARY KEY AUTOINCREMENT, time_utc TEXT NOT NULL, kind TEXT NOT NULL, summary TEXT NOT NULL,
  undone INTEGER NOT NULL CHECK (undone IN (0, 1)),
  undoable INTEGER NOT NULL CHECK (undoable IN (0, 1)));
CREATE TABLE edit_change(
  seq INTEGER NOT NULL REFERENCES edit_log(seq) ON DELETE CASCADE,
  position INTEGER NOT NULL, model_id INTEGER NOT NULL, model_position INTEGER NOT NULL,
  before BLOB, before_crc INTEGER, after BLOB, after_crc INTEGER,
  shared_heavy INTEGER NOT NULL CHECK (shared_heavy IN (0, 1)),
  PRIMARY KEY (seq, position)) WITHOUT ROWID;
)sql";

// One upgrade step: SQL that turns schema version from_version into
// from_version + 1 (user_version is set by the runner).
struct Migration {
  int from_version;
  std::string summary;  // for messages ("local models get a colour column")
  std::string sql;
};

// The steps of this Facet, oldest first (none yet: version 1 is the first).
const std::vector<Migration>& migrations();

// Runs the steps from `from_version` up to `to_version` and sets
// user_version, in one transaction: on any failure nothing changes and
// InputError(where, "cannot upgrade ...") is thrown. A version without a
// step is refused the same way.
void upgrade(sqlite3* db, int from_version, int to_version, const std::vector<Migration>& steps,
             const std::string& where);

}  // namespace facet::maps::schema
