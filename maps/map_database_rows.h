// The map database's rows (schema: map_database_schema.h) to and from
// recognition::Map: internal to map_database.cpp. Every function runs inside
// the caller's transaction.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/recognition/local_model.h"
#include "maps/sqlite_db.h"

namespace facet::maps::rows {

// CRC-32 as stored in the *_crc columns.
uint32_t crcOf(std::string_view bytes);

// The whole content: map_info (created_utc kept when the row is there),
// parameters and every local model (positions 0..n-1). Edit log untouched.
void writeWholeMap(sql::Connection& db, const recognition::Map& map, const std::string& now_utc);

// Writes local models one at a time (statements prepared once).
class ModelWriter {
 public:
  explicit ModelWriter(sql::Connection& db);
  void insert(const recognition::LocalModel& lm, int64_t position);
  // `stored` is the row's state now; only what differs is rewritten (a
  // rename rewrites one row, flagging a feature a few annotation rows).
  void update(const recognition::LocalModel& stored, const recognition::LocalModel& lm);
  void remove(int id);

 private:
  void writeSources(const recognition::LocalModel& lm);
  void writeTags(const recognition::LocalModel& lm);
  void writeAnnotations(const recognition::LocalModel& lm);
  sql::Connection& db_;
  sql::Statement insert_model_, insert_source_, insert_tag_, insert_annotation_;
};

struct StoredModel {
  int64_t position = 0;
  uint32_t features_crc = 0;
};
std::optional<StoredModel> findModel(sql::Connection& db, int id);
int64_t nextPosition(sql::Connection& db);

// The whole map; a corrupt blob or an annotation of a feature that is not
// there throws InputError(where, "local model id 7 (\"frame-57\"): ...").
recognition::Map readWholeMap(sql::Connection& db);
// One local model by id (nullopt: none), decoded as readWholeMap() does;
// `descriptor` is the map's (for the value checks).
std::optional<recognition::LocalModel> readModel(sql::Connection& db, int id, const std::string& descriptor);

// Every blob's CRC (features, thumbnails, the edit log's states): "" or the
// first mismatch.
std::string blobProblem(sql::Connection& db);

}  // namespace facet::maps::rows
