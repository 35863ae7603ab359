#include "maps/map_database_rows.h"

#include <unordered_map>

#include "core/error.h"
#include "maps/map_file.h"
#include "maps/map_file_format.h"

#ifndef FACET_VERSION_STRING
#define FACET_VERSION_STRING "unknown"
#endif

namespace facet::maps::rows {

using recognition::LocalModel;
using recognition::Map;

namespace {

std::string_view bytesOf(const std::vector<uint8_t>& v) {
  return std::string_view(reinterpret_cast<const char*>(v.data()), v.size());
}

std::string poseBlob(const Eigen::Isometry3d& T) {
  std::string b;
  format::ByteWriter(&b).pose(T);
  return b;
}

std::string vectorBlob(const Eigen::Vector3d& v) {
  std::string b;
  format::ByteWriter(&b).f64s(v);
  return b;
}

// Blob lengths are fixed by the schema's CHECKs, so these cannot run short.
Eigen::Isometry3d poseFrom(std::string_view blob, const std::string& where) {
  if (blob.size() != format::kPoseBytes) throw InputError(where, "a pose blob is not 96 bytes long");
  format::ByteReader r(blob, where);
  return r.pose();
}

std::string label(int id, const std::string& name) {
  return "local model id " + std::to_string(id) + " (\"" + name + "\")";
}

// Query text for all local models or (with "WHERE model_id = ?1") one.
std::string sourcesSql(const char* filter) {
  return std::string("SELECT model_id, frame, T_model_source FROM source_frame ") + filter +
         " ORDER BY model_id, position";
}
std::string tagsSql(const char* filter) {
  return std::string("SELECT model_id, tag FROM tag ") + filter + " ORDER BY model_id, position";
}
std::string annotationsSql(const char* filter) {
  return std::string("SELECT model_id, kind, feature_index, ignored, label FROM feature_annotation ") + filter;
}

constexpr const char* kModelColumns =
    "SELECT id, name, T_map_model, gravity, notes, edited_utc, features, features_crc, thumbnail_jpeg, "
    "thumbnail_crc FROM local_model ";

LocalModel decodeRow(const sql::Statement& s, const std::string& where) {
  LocalModel lm;
  lm.id = int(s.integer(0));
  lm.name = s.text(1);
  const std::string who = label(lm.id, lm.name);
  lm.T_map_model = poseFrom(s.blob(2), where);
  const std::string_view gravity = s.blob(3);
  if (gravity.size() != 24) throw InputError(where, who + ": the gravity blob is not 24 bytes long");
  format::ByteReader g(gravity, where);
  g.f64s(lm.gravity);
  lm.notes = s.text(4);
  lm.edited_utc = s.text(5);
  const std::string_view features = s.blob(6);
  if (crcOf(features) != uint32_t(s.integer(7)))
    throw InputError(where, who + ": its features are damaged (checksum mismatch)");
  decodeModelFeatures(features, &lm, where, who);
  const std::string_view jpeg = s.blob(8);
  if (crcOf(jpeg) != uint32_t(s.integer(9)))
    throw InputError(where, who + ": its thumbnail is damaged (checksum mismatch)");
  lm.thumbnail_jpeg.assign(jpeg.begin(), jpeg.end());
  return lm;
}

// Sources, tags and annotations for the models in `byId` (rows of other
// ids, which foreign keys rule out, are an error).
void attachDetails(sql::Connection& db, const char* filter, int id, std::unordered_map<int, LocalModel*>& byId) {
  const std::string& where = db.where();
  const auto find = [&](int64_t model_id, const char* what) {
    const auto it = byId.find(int(model_id));
    if (it == byId.end())
      throw InputError(where, std::string("the file is damaged: ") + what + " of local model id " +
                                  std::to_string(model_id) + ", which is not there");
    return it->second;
  };
  const auto bindId = [&](sql::Statement& s) {
    if (filter[0]) s.bind(1, id);
  };
  sql::Statement src = db.prepare(sourcesSql(filter).c_str());
  bindId(src);
  while (src.step()) {
    LocalModel* lm = find(src.integer(0), "a source frame");
    lm->source_frames.push_back(src.text(1));
    lm->T_model_source.push_back(poseFrom(src.blob(2), where));
  }
  sql::Statement tags = db.prepare(tagsSql(filter).c_str());
  bindId(tags);
  while (tags.step()) find(tags.integer(0), "a tag")->tags.push_back(tags.text(1));
  sql::Statement ann = db.prepare(annotationsSql(filter).c_str());
  bindId(ann);
  while (ann.step()) {
    LocalModel* lm = find(ann.integer(0), "an annotation");
    const std::string kind = ann.text(1);
    const int64_t k = ann.integer(2);
    const bool surface = kind == "surface";
    const size_t count = surface ? lm->surfaces.size() : lm->lines.size();
    if (k < 0 || uint64_t(k) >= count)
      throw InputError(where, label(lm->id, lm->name) + ": an annotation names " + kind + " " + std::to_string(k) +
                                  ", but it has " + std::to_string(count) + " " + kind + "s");
    if (surface) {
      lm->surfaces[size_t(k)].ignored = ann.integer(3) != 0;
      lm->surfaces[size_t(k)].label = ann.text(4);
    } else {
      lm->lines[size_t(k)].ignored = ann.integer(3) != 0;
      lm->lines[size_t(k)].label = ann.text(4);
    }
  }
}

}  // namespace

uint32_t crcOf(std::string_view bytes) { return format::crc32(bytes.data(), bytes.size()); }

ModelWriter::ModelWriter(sql::Connection& db)
    : db_(db),
      insert_model_(db.prepare(
          "INSERT INTO local_model(id, position, name, T_map_model, gravity, notes, edited_utc, features, "
          "features_crc, thumbnail_jpeg, thumbnail_crc) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)")),
      insert_source_(db.prepare(
          "INSERT INTO source_frame(model_id, position, frame, T_model_source) VALUES (?1, ?2, ?3, ?4)")),
      insert_tag_(db.prepare("INSERT INTO tag(model_id, position, tag) VALUES (?1, ?2, ?3)")),
      insert_annotation_(db.prepare(
          "INSERT INTO feature_annotation(model_id, kind, feature_index, ignored, label) "
          "VALUES (?1, ?2, ?3, ?4, ?5)")) {}

void ModelWriter::insert(const LocalModel& lm, int64_t position) {
  const std::string features = encodeModelFeatures(lm);
  const std::string_view jpeg = bytesOf(lm.thumbnail_jpeg);
  insert_model_.bind(1, lm.id)
      .bind(2, position)
      .bindText(3, lm.name)
      .bindBlob(4, poseBlob(lm.T_map_model))
      .bindBlob(5, vectorBlob(lm.gravity))
      .bindText(6, lm.notes)
      .bindText(7, lm.edited_utc)
      .bindBlob(8, features)
      .bind(9, crcOf(features))
      .bindBlob(10, jpeg)
      .bind(11, crcOf(jpeg))
      .run();
  writeSources(lm);
  writeTags(lm);
  writeAnnotations(lm);
}

void ModelWriter::writeSources(const LocalModel& lm) {
  for (size_t i = 0; i < lm.source_frames.size(); ++i)
    insert_source_.bind(1, lm.id)
        .bind(2, int64_t(i))
        .bindText(3, lm.source_frames[i])
        .bindBlob(4, poseBlob(lm.T_model_source[i]))
        .run();
}

void ModelWriter::writeTags(const LocalModel& lm) {
  for (size_t i = 0; i < lm.tags.size(); ++i)
    insert_tag_.bind(1, lm.id).bind(2, int64_t(i)).bindText(3, lm.tags[i]).run();
}

void ModelWriter::writeAnnotations(const LocalModel& lm) {
  const auto put = [&](const char* kind, size_t k, bool ignored, const std::string& text) {
    if (!ignored && text.empty()) return;  // unflagged features have no row
    insert_annotation_.bind(1, lm.id).bindText(2, kind).bind(3, int64_t(k)).bind(4, ignored ? 1 : 0);
    insert_annotation_.bindText(5, text).run();
  };
  for (size_t k = 0; k < lm.surfaces.size(); ++k) put("surface", k, lm.surfaces[k].ignored, lm.surfaces[k].label);
  for (size_t k = 0; k < lm.lines.size(); ++k) put("line", k, lm.lines[k].ignored, lm.lines[k].label);
}

void ModelWriter::update(const LocalModel& stored, const LocalModel& lm) {
  {
    sql::Statement s = db_.prepare(
        "UPDATE local_model SET name = ?2, T_map_model = ?3, gravity = ?4, notes = ?5, edited_utc = ?6 "
        "WHERE id = ?1");
    s.bind(1, lm.id).bindText(2, lm.name).bindBlob(3, poseBlob(lm.T_map_model)).bindBlob(4, vectorBlob(lm.gravity));
    s.bindText(5, lm.notes).bindText(6, lm.edited_utc).run();
  }
  const std::string features = encodeModelFeatures(lm);
  if (features != encodeModelFeatures(stored)) {
    sql::Statement s = db_.prepare("UPDATE local_model SET features = ?2, features_crc = ?3 WHERE id = ?1");
    s.bind(1, lm.id).bindBlob(2, features).bind(3, crcOf(features)).run();
  }
  if (lm.thumbnail_jpeg != stored.thumbnail_jpeg) {
    sql::Statement s = db_.prepare("UPDATE local_model SET thumbnail_jpeg = ?2, thumbnail_crc = ?3 WHERE id = ?1");
    s.bind(1, lm.id).bindBlob(2, bytesOf(lm.thumbnail_jpeg)).bind(3, crcOf(bytesOf(lm.thumbnail_jpeg))).run();
  }
  const auto removeRows = [&](const char* sql_text) {
    sql::Statement s = db_.prepare(sql_text);
    s.bind(1, lm.id).run();
  };
  bool sources_same = lm.source_frames == stored.source_frames && lm.T_model_source.size() == stored.T_model_source.size();
  for (size_t i = 0; sources_same && i < lm.T_model_source.size(); ++i)
    sources_same = poseBlob(lm.T_model_source[i]) == poseBlob(stored.T_model_source[i]);
  if (!sources_same) {
    removeRows("DELETE FROM source_frame WHERE model_id = ?1");
    writeSources(lm);
  }
  if (lm.tags != stored.tags) {
    removeRows("DELETE FROM tag WHERE model_id = ?1");
    writeTags(lm);
  }
  const auto flags = [](const LocalModel& m) {
    std::string f;
    format::ByteWriter w(&f);
    for (const auto& s : m.surfaces) w.u8(s.ignored), w.str(s.label);
    for (const auto& l : m.lines) w.u8(l.ignored), w.str(l.label);
    return f;
  };
  if (flags(lm) != flags(stored) || lm.surfaces.size() != stored.surfaces.size() ||
      lm.lines.size() != stored.lines.size()) {
    removeRows("DELETE FROM feature_annotation WHERE model_id = ?1");
    writeAnnotations(lm);
  }
}

void ModelWriter::remove(int id) {
  sql::Statement s = db_.prepare("DELETE FROM local_model WHERE id = ?1");
  s.bind(1, id).run();  // sources, tags and annotations go with it (ON DELETE CASCADE)
}

void writeWholeMap(sql::Connection& db, const Map& map, const std::string& now_utc) {
  db.exec("DELETE FROM local_model; DELETE FROM parameter;");
  {
    sql::Statement s = db.prepare(
        "INSERT INTO map_info(singleton, camera_width, camera_height, camera_fx, camera_fy, camera_cx, camera_cy, "
        "descriptor, source, poses_known, created_utc, facet_version) "
        "VALUES (1, ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11) "
        "ON CONFLICT(singleton) DO UPDATE SET camera_width = ?1, camera_height = ?2, camera_fx = ?3, "
        "camera_fy = ?4, camera_cx = ?5, camera_cy = ?6, descriptor = ?7, source = ?8, poses_known = ?9, "
        "facet_version = ?11");
    const PinholeIntrinsics& c = map.camera;
    s.bind(1, c.width).bind(2, c.height).bindDouble(3, c.fx).bindDouble(4, c.fy).bindDouble(5, c.cx);
    s.bindDouble(6, c.cy).bindText(7, map.descriptor).bindText(8, map.source).bind(9, map.poses_known ? 1 : 0);
    s.bindText(10, now_utc).bindText(11, FACET_VERSION_STRING).run();
  }
  sql::Statement param = db.prepare("INSERT INTO parameter(position, name, value) VALUES (?1, ?2, ?3)");
  for (size_t i = 0; i < map.params.size(); ++i)
    param.bind(1, int64_t(i)).bindText(2, map.params[i].first).bindDouble(3, map.params[i].second).run();
  ModelWriter writer(db);
  for (size_t i = 0; i < map.models.size(); ++i) writer.insert(map.models[i], int64_t(i));
}

std::optional<StoredModel> findModel(sql::Connection& db, int id) {
  sql::Statement s = db.prepare("SELECT position, features_crc FROM local_model WHERE id = ?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return StoredModel{s.integer(0), uint32_t(s.integer(1))};
}

int64_t nextPosition(sql::Connection& db) {
  return db.scalar("SELECT coalesce(max(position), -1) + 1 FROM local_model");
}

Map readWholeMap(sql::Connection& db) {
  const std::string& where = db.where();
  Map map;
  {
    sql::Statement s = db.prepare(
        "SELECT camera_width, camera_height, camera_fx, camera_fy, camera_cx, camera_cy, descriptor, source, "
        "poses_known FROM map_info");
    if (!s.step()) throw InputError(where, "the file is damaged: the map_info row is missing");
    map.camera.width = int(s.integer(0));
    map.camera.height = int(s.integer(1));
    map.camera.fx = s.real(2);
    map.camera.fy = s.real(3);
    map.camera.cx = s.real(4);
    map.camera.cy = s.real(5);
    map.descriptor = s.text(6);
    map.source = s.text(7);
    map.poses_known = s.integer(8) != 0;
  }
  {
    sql::Statement s = db.prepare("SELECT name, value FROM parameter ORDER BY position");
    while (s.step()) map.params.emplace_back(s.text(0), s.real(1));
  }
  std::unordered_map<int, LocalModel*> byId;
  {
    sql::Statement s = db.prepare((std::string(kModelColumns) + "ORDER BY position").c_str());
    while (s.step()) map.models.push_back(decodeRow(s, where));
  }
  for (LocalModel& lm : map.models) byId[lm.id] = &lm;
  attachDetails(db, "", 0, byId);
  checkMap(map, where, "invalid map: ");
  return map;
}

std::optional<LocalModel> readModel(sql::Connection& db, int id, const std::string& descriptor) {
  sql::Statement s = db.prepare((std::string(kModelColumns) + "WHERE id = ?1").c_str());
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  LocalModel lm = decodeRow(s, db.where());
  std::unordered_map<int, LocalModel*> byId{{id, &lm}};
  attachDetails(db, "WHERE model_id = ?1", id, byId);
  checkLocalModel(lm, descriptor, db.where(), "invalid map: ", label(lm.id, lm.name));
  return lm;
}

std::string blobProblem(sql::Connection& db) {
  {
    sql::Statement s =
        db.prepare("SELECT id, name, features, features_crc, thumbnail_jpeg, thumbnail_crc FROM local_model");
    while (s.step()) {
      if (crcOf(s.blob(2)) != uint32_t(s.integer(3)))
        return label(int(s.integer(0)), s.text(1)) + ": its features are damaged (checksum mismatch)";
      if (crcOf(s.blob(4)) != uint32_t(s.integer(5)))
        return label(int(s.integer(0)), s.text(1)) + ": its thumbnail is damaged (checksum mismatch)";
    }
  }
  sql::Statement s = db.prepare("SELECT seq, model_id, before, before_crc, after, after_crc FROM edit_change");
  while (s.step())
    for (int c : {2, 4})
      if (!s.isNull(c) && crcOf(s.blob(c)) != uint32_t(s.integer(c + 1)))
        return "edit log entry " + std::to_string(s.integer(0)) + ": the " + (c == 2 ? "before" : "after") +
               " state of local model id " + std::to_string(s.integer(1)) + " is damaged (checksum mismatch)";
  return "";
}

}  // namespace facet::maps::rows
