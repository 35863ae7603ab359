#include "maps/map_database.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <set>
#include <stdexcept>

#include "core/error.h"
#include "maps/map_database_rows.h"
#include "maps/map_database_schema.h"
#include "maps/map_file.h"
#include "maps/sqlite_db.h"

namespace facet::maps {

namespace fs = std::filesystem;
using recognition::LocalModel;
using recognition::Map;

namespace {

// The parts of a local model an annotation edit never changes and that make
// up most of its record (schema: edit_change.shared_heavy).
bool sameHeavyParts(const LocalModel& a, const LocalModel& b) {
  if (a.thumbnail_jpeg != b.thumbnail_jpeg || a.surfaces.size() != b.surfaces.size()) return false;
  for (size_t i = 0; i < a.surfaces.size(); ++i) {
    const auto& x = a.surfaces[i];
    const auto& y = b.surfaces[i];
    if (x.outline_m != y.outline_m || x.outline_triangles != y.outline_triangles || x.samples_m != y.samples_m ||
        x.descriptor.cells != y.descriptor.cells || x.descriptor.weights != y.descriptor.weights ||
        x.descriptor.samples != y.descriptor.samples)
      return false;
  }
  return true;
}

LocalModel withoutHeavyParts(LocalModel m) {
  m.thumbnail_jpeg.clear();
  for (auto& s : m.surfaces) {
    s.outline_m.clear();
    s.outline_triangles.clear();
    s.samples_m.clear();
    s.descriptor = {};
  }
  return m;
}

// False when `from` has another number of surfaces.
bool restoreHeavyParts(LocalModel* m, const LocalModel& from) {
  if (m->surfaces.size() != from.surfaces.size()) return false;
  m->thumbnail_jpeg = from.thumbnail_jpeg;
  for (size_t i = 0; i < m->surfaces.size(); ++i) {
    auto& s = m->surfaces[i];
    const auto& f = from.surfaces[i];
    s.outline_m = f.outline_m;
    s.outline_triangles = f.outline_triangles;
    s.samples_m = f.samples_m;
    s.descriptor = f.descriptor;
  }
  return true;
}

constexpr char kSqliteMagic[16] = {'S', 'Q', 'L', 'i', 't', 'e', ' ', 'f', 'o', 'r', 'm', 'a', 't', ' ', '3', '\0'};
constexpr int kBusyTimeoutMs = 5000;

std::string nowUtc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

fs::path sibling(const fs::path& path, const char* suffix) { return fs::path(path.string() + suffix); }

bool existsNoThrow(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

uint64_t sizeOrZero(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : uint64_t(n);
}

uint32_t be(const unsigned char* p, int n) {
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = v << 8 | p[i];
  return v;
}

// The checks that need no SQLite: the file is there, is a database, and is
// as long as its header says (SQLite would read the missing pages as zeros
// or report "malformed" only on some queries).
void checkFile(const fs::path& path, bool* read_only) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    throw InputError(path, err == ENOENT ? "no such file" : std::string("cannot open: ") + std::strerror(err));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path, "is a folder, not a map database");
  if (!S_ISREG(st.st_mode)) throw InputError(path, "is not a regular file");
  // st_mode, not access(): root may write anything, but a map its owner
  // write-protected is opened read-only for root too.
  if ((st.st_mode & 0222) == 0) *read_only = true;
  unsigned char head[100] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(head), sizeof head);
  const size_t got = size_t(in.gcount());
  if (!in && !in.eof()) throw InputError(path, "cannot read the file");
  if (got == 0) throw InputError(path, "an empty file");
  if (got >= 8 && std::memcmp(head, "FACETMAP", 8) == 0)
    throw InputError(path, "is a map file of the earlier FACETMAP format, not a map database (loadAnyMap() reads "
                           "it; saving it as a database converts it)");
  if (std::memcmp(head, kSqliteMagic, std::min<size_t>(got, 16)) != 0)
    throw InputError(path, "not a Facet map (neither a map database nor a FACETMAP file)");
  if (got < sizeof head)
    throw InputError(path, "truncated: the file ends at byte " + std::to_string(got) + ", inside the database header");
  const uint32_t page_bytes = be(head + 16, 2) == 1 ? 65536 : be(head + 16, 2);
  const uint64_t pages = be(head + 28, 4);
  // The header's page count is valid when the change counter matches
  // "version-valid-for"; committed pages still in the -wal may extend it.
  const bool count_valid = be(head + 24, 4) == be(head + 92, 4) && pages > 0;
  if (count_valid && sizeOrZero(sibling(path, "-wal")) == 0 && uint64_t(st.st_size) < pages * page_bytes)
    throw InputError(path, "truncated: the file holds " + std::to_string(st.st_size) + " bytes but its header says " +
                               std::to_string(pages * page_bytes) + " (it was cut short, e.g. by an interrupted copy)");
}

// Read-only: with no -wal and no -shm nothing is open and nothing is
// pending, so `immutable=1` reads the file without creating either (SQLite
// would otherwise create both next to it, and leave them). With them,
// `mode=ro` shares them with the writer; when the -shm cannot be used (a
// read-only folder), immutable=1 is safe only if the -wal holds nothing.
sql::Connection connect(const fs::path& path, bool read_only) {
  const std::string where = path.string();
  if (!read_only)
    return sql::Connection(sql::fileUri(path, "mode=rw"), SQLITE_OPEN_READWRITE, where);
  const bool wal = existsNoThrow(sibling(path, "-wal")), shm = existsNoThrow(sibling(path, "-shm"));
  if (!wal && !shm) return sql::Connection(sql::fileUri(path, "immutable=1"), SQLITE_OPEN_READONLY, where);
  sql::Connection c(sql::fileUri(path, "mode=ro"), SQLITE_OPEN_READONLY, where);
  const int rc = sqlite3_exec(c.get(), "SELECT count(*) FROM sqlite_schema", nullptr, nullptr, nullptr);
  if (rc == SQLITE_OK) return c;
  const int primary = rc & 0xFF;
  if ((primary == SQLITE_CANTOPEN || primary == SQLITE_READONLY) && sizeOrZero(sibling(path, "-wal")) == 0)
    return sql::Connection(sql::fileUri(path, "immutable=1"), SQLITE_OPEN_READONLY, where);
  if (primary == SQLITE_CANTOPEN || primary == SQLITE_READONLY)
    throw InputError(path, "cannot be read here: its latest changes are in " + sibling(path, "-wal").string() +
                               ", which a read-only open can only use with a -shm file it cannot create in this "
                               "folder; open it once where the folder can be written");
  c.fail(rc, "cannot read the map");
}

void syncPath(const fs::path& p, int flags) {
  const int fd = ::open(p.empty() ? "." : p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return;  // best effort for folders (some file systems refuse)
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && !(flags & O_DIRECTORY)) throw InputError(p, std::string("cannot sync: ") + std::strerror(err));
}

void removeQuiet(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

void removeDatabaseFiles(const fs::path& p) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) removeQuiet(sibling(p, suffix));
}

// A map at PATH whose -wal still exists (a writer was killed) would pair
// that -wal with the new file renamed over it, and SQLite would replay the
// old pages into the new map. Checkpoint it first; if the -wal stays, a
// program has the map open.
void settleOldMap(const fs::path& path) {
  if (!existsNoThrow(sibling(path, "-wal"))) return;
  try {
    bool read_only = false;
    checkFile(path, &read_only);
    sql::Connection old(sql::fileUri(path, "mode=rw"), SQLITE_OPEN_READWRITE, path.string());
    sqlite3_busy_timeout(old.get(), kBusyTimeoutMs);
    old.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  } catch (const InputError&) {
    // Not a database (or damaged): its -wal belongs to nothing worth keeping.
    removeQuiet(sibling(path, "-wal"));
  }
  if (existsNoThrow(sibling(path, "-wal")))
    throw InputError(path, "is open in another program (its -wal file is in use); close it there first");
}

void writeNewDatabase(const fs::path& file, const Map& map, const std::string& where) {
  sql::Connection db(sql::fileUri(file, "mode=rwc"), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, where);
  // 16 KiB pages: a local model's ~100 KB of blobs spans 7 overflow pages
  // rather than 26 (loading walks fewer pages), while an edit's WAL frames
  // stay small. Set before the first write; WAL fixes it for good.
  db.exec("PRAGMA page_size=16384; PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;");
  sql::Transaction t(db);
  db.exec(("PRAGMA application_id=" + std::to_string(schema::kApplicationId)).c_str());
  db.exec(schema::kCreateSql);
  rows::writeWholeMap(db, map, nowUtc());
  db.exec(("PRAGMA user_version=" + std::to_string(kMapSchemaVersion)).c_str());
  t.commit();
  // Into the main file, so that closing removes the -wal and the file alone
  // holds the map when it is renamed.
  db.exec("PRAGMA wal_checkpoint(TRUNCATE)");
}

}  // namespace

// ------------------------------------------------------------ schema upgrades

const std::vector<schema::Migration>& schema::migrations() {
  static const std::vector<Migration> kSteps;  // version 1 is the first
  return kSteps;
}

void schema::upgrade(sqlite3* raw, int from_version, int to_version, const std::vector<Migration>& steps,
                     const std::string& where) {
  sql::Connection db(raw, where);
  try {
    sql::Transaction t(db);
    for (int v = from_version; v < to_version; ++v) {
      const Migration* step = nullptr;
      for (const Migration& m : steps)
        if (m.from_version == v) step = &m;
      if (!step) throw InputError(where, "no step from schema version " + std::to_string(v));
      try {
        db.exec(step->sql.c_str());
      } catch (const InputError& e) {
        throw InputError(where, "step " + std::to_string(v) + " -> " + std::to_string(v + 1) + " (" + step->summary +
                                    ") failed: " + e.problem());
      }
    }
    db.exec(("PRAGMA user_version=" + std::to_string(to_version)).c_str());
    t.commit();
  } catch (const InputError& e) {
    (void)db.release();
    throw InputError(where, "cannot upgrade schema version " + std::to_string(from_version) + " to " +
                                std::to_string(to_version) + " (the file is unchanged): " + e.problem());
  }
  (void)db.release();  // the caller owns the connection
}

// ------------------------------------------------------------ MapDatabase

struct MapDatabase::Impl {
  fs::path path;
  sql::Connection db;
  bool read_only = false;
  int schema_version = 0;
  std::string descriptor;  // map_info's, for checking the local models of edits

  [[noreturn]] void fail(const std::string& doing, const InputError& e) const {
    throw InputError(path, doing + ": " + e.problem());
  }
  void requireWritable() const {
    if (read_only)
      throw InputError(path, "the map is read-only (opened read-only, or the file is write-protected); the change "
                             "was not saved");
  }
  void readDescriptor() {
    sql::Statement s = db.prepare("SELECT descriptor FROM map_info");
    if (!s.step()) throw InputError(path, "the file is damaged: the map_info row is missing");
    descriptor = s.text(0);
  }
  EditRecord appendLog(const std::string& kind, const std::string& summary, bool undoable);
  void dropRedo() { db.exec("DELETE FROM edit_log WHERE undone = 1"); }  // their changes cascade
  std::optional<EditRecord> walk(bool undo, std::vector<ModelChange>* applied);
  void applyChange(rows::ModelWriter& w, int id, const std::optional<LocalModel>& from,
                   const std::optional<LocalModel>& to, int64_t position, const std::string& mismatch);
};

EditRecord MapDatabase::Impl::appendLog(const std::string& kind, const std::string& summary, bool undoable) {
  EditRecord r;
  r.time_utc = nowUtc();
  r.kind = kind;
  r.summary = summary;
  sql::Statement s = db.prepare(
      "INSERT INTO edit_log(time_utc, kind, summary, undone, undoable) "
      "VALUES (?1, ?2, ?3, 0, ?4) RETURNING seq");
  s.bindText(1, r.time_utc).bindText(2, kind).bindText(3, summary).bind(4, undoable ? 1 : 0);
  if (!s.step()) throw InputError(path, "the edit log entry was not written");
  r.seq = s.integer(0);
  s.reset();
  return r;
}

// Writes `to` over the stored model, which must be `from` (nullopt: absent).
void MapDatabase::Impl::applyChange(rows::ModelWriter& w, int id, const std::optional<LocalModel>& from,
                                    const std::optional<LocalModel>& to, int64_t position,
                                    const std::string& mismatch) {
  const std::optional<LocalModel> stored = rows::readModel(db, id, descriptor);
  if (stored.has_value() != from.has_value() ||
      (stored && encodeLocalModel(*stored) != encodeLocalModel(*from)))
    throw InputError(path, mismatch);
  if (to && stored)
    w.update(*stored, *to);
  else if (to)
    w.insert(*to, position);
  else
    w.remove(id);
}

MapDatabase::MapDatabase(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MapDatabase::MapDatabase(MapDatabase&&) noexcept = default;
MapDatabase& MapDatabase::operator=(MapDatabase&&) noexcept = default;
MapDatabase::~MapDatabase() = default;

const fs::path& MapDatabase::path() const { return impl_->path; }
bool MapDatabase::readOnly() const { return impl_->read_only; }
int MapDatabase::schemaVersion() const { return impl_->schema_version; }

MapDatabase MapDatabase::create(const fs::path& path, const Map& map) {
  if (existsNoThrow(path)) throw InputError(path, "already exists (open it, or save over it with saveMapDatabase)");
  saveMapDatabase(map, path);
  return open(path, OpenMode::kReadWrite);
}

MapDatabase MapDatabase::open(const fs::path& path, OpenMode mode) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->read_only = mode == OpenMode::kReadOnly;
  checkFile(path, &impl->read_only);
  impl->db = connect(path, impl->read_only);
  sql::Connection& db = impl->db;
  sqlite3_busy_timeout(db.get(), kBusyTimeoutMs);
  try {
    // Reads straight from the page cache instead of copying each page
    // (loading reads every blob once; SQLite caps this at its compiled maximum).
    db.exec("PRAGMA mmap_size=1073741824");
    if (db.scalar("PRAGMA application_id") != schema::kApplicationId)
      throw InputError(path, "not a Facet map database (a SQLite database of another program)");
    const int version = int(db.scalar("PRAGMA user_version"));
    impl->schema_version = version;
    if (version > kMapSchemaVersion)
      throw InputError(path, "map database schema version " + std::to_string(version) +
                                 " is newer than this Facet reads (" + std::to_string(kMapSchemaVersion) +
                                 "); update Facet");
    {
      sql::Statement check = db.prepare("PRAGMA quick_check(1)");
      if (check.step() && check.text(0) != "ok") throw InputError(path, "the file is damaged (" + check.text(0) + ")");
    }
    if (version < kMapSchemaVersion && impl->read_only) {
      // Upgrade a copy in memory: a read-only open leaves the file as it is.
      sqlite3* mem = nullptr;
      if (sqlite3_open(":memory:", &mem) != SQLITE_OK) throw InputError(path, "out of memory");
      sql::Connection copy(mem, path.string());
      sqlite3_backup* b = sqlite3_backup_init(mem, "main", db.get(), "main");
      if (!b || sqlite3_backup_step(b, -1) != SQLITE_DONE) {
        sqlite3_backup_finish(b);
        copy.fail(sqlite3_errcode(mem), "cannot read the map");
      }
      sqlite3_backup_finish(b);
      db = std::move(copy);
    }
    if (version < kMapSchemaVersion) schema::upgrade(db.get(), version, kMapSchemaVersion, schema::migrations(), path);
    if (!impl->read_only) db.exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL;");
    db.exec("PRAGMA foreign_keys=ON");
    impl->readDescriptor();
  } catch (const InputError& e) {
    // Messages from these checks already name the file.
    if (e.where() == path.string()) throw;
    throw InputError(path, e.problem());
  }
  return MapDatabase(std::move(impl));
}

Map MapDatabase::load() const { return rows::readWholeMap(impl_->db); }

EditRecord MapDatabase::commitEdit(const std::string& kind, const std::string& summary,
                                   const std::vector<ModelChange>& changes) {
  Impl& m = *impl_;
  m.requireWritable();
  std::set<int> ids;
  for (const ModelChange& c : changes) {
    const std::string who = "local model id " + std::to_string(c.id);
    if (!c.before && !c.after) throw std::invalid_argument("commitEdit: " + who + " has neither a before nor an after");
    if ((c.before && c.before->id != c.id) || (c.after && c.after->id != c.id))
      throw std::invalid_argument("commitEdit: " + who + ": the states carry another id");
    if (!ids.insert(c.id).second) throw std::invalid_argument("commitEdit: " + who + " is changed twice");
    if (c.after) checkLocalModel(*c.after, m.descriptor, m.path, "cannot save an invalid edit: ", who);
  }
  try {
    sql::Transaction t(m.db);
    rows::ModelWriter writer(m.db);
    std::vector<int64_t> positions;
    for (const ModelChange& c : changes) {
      const auto found = rows::findModel(m.db, c.id);
      positions.push_back(found ? found->position : rows::nextPosition(m.db));
      m.applyChange(writer, c.id, c.before, c.after, positions.back(),
                    "the edit's state before does not match local model id " + std::to_string(c.id) +
                        " in the map database (the editor and the file disagree)");
    }
    m.dropRedo();
    EditRecord record = m.appendLog(kind, summary, true);
    sql::Statement put = m.db.prepare(
        "INSERT INTO edit_change(seq, position, model_id, model_position, before, before_crc, after, after_crc, "
        "shared_heavy) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
    for (size_t i = 0; i < changes.size(); ++i) {
      const ModelChange& c = changes[i];
      const bool shared = c.before && c.after && sameHeavyParts(*c.before, *c.after);
      put.bind(1, record.seq).bind(2, int64_t(i)).bind(3, c.id).bind(4, positions[i]).bind(9, shared ? 1 : 0);
      int col = 5;
      for (const std::optional<LocalModel>* state : {&c.before, &c.after}) {
        if (*state) {
          const std::string blob = encodeLocalModel(shared ? withoutHeavyParts(**state) : **state);
          put.bindBlob(col, blob).bind(col + 1, rows::crcOf(blob));
        }  // else NULL (reset() cleared the bindings)
        col += 2;
      }
      put.run();
    }
    t.commit();
    return record;
  } catch (const InputError& e) {
    m.fail("cannot save the edit (the map is as it was)", e);
  }
}

std::optional<EditRecord> MapDatabase::Impl::walk(bool undo, std::vector<ModelChange>* applied) {
  requireWritable();
  sql::Transaction t(db);
  sql::Statement pick = db.prepare(
      undo ? "SELECT seq, time_utc, kind, summary, undoable FROM edit_log WHERE undone = 0 ORDER BY seq DESC LIMIT 1"
           : "SELECT seq, time_utc, kind, summary, undoable FROM edit_log WHERE undone = 1 ORDER BY seq LIMIT 1");
  if (!pick.step() || pick.integer(4) == 0) return std::nullopt;  // nothing, or a whole-map replacement
  EditRecord r{pick.integer(0), pick.text(1), pick.text(2), pick.text(3), undo};
  pick.reset();
  const std::string entry = "edit log entry " + std::to_string(r.seq);
  struct Step {
    ModelChange change;  // as logged: before -> after
    int64_t position;
  };
  std::vector<Step> steps;
  {
    sql::Statement s = db.prepare(
        "SELECT model_id, model_position, before, before_crc, after, after_crc, shared_heavy FROM edit_change "
        "WHERE seq = ?1 ORDER BY position");
    s.bind(1, r.seq);
    while (s.step()) {
      Step st{{int(s.integer(0)), std::nullopt, std::nullopt}, s.integer(1)};
      const std::string who = "local model id " + std::to_string(st.change.id);
      // The heavy parts the records lack are the stored model's (see the schema).
      std::optional<LocalModel> heavy;
      if (s.integer(6) != 0) {
        heavy = rows::readModel(db, st.change.id, descriptor);
        if (!heavy)
          throw InputError(path, entry + " does not match the map: " + who + " is not there; it cannot be " +
                                     (undo ? "undone" : "redone"));
      }
      for (int c : {2, 4}) {
        if (s.isNull(c)) continue;
        const char* which = c == 2 ? "before" : "after";
        if (rows::crcOf(s.blob(c)) != uint32_t(s.integer(c + 1)))
          throw InputError(path, entry + ": the " + std::string(which) + " state of " + who +
                                     " is damaged (checksum mismatch)");
        LocalModel lm = decodeLocalModel(s.blob(c), path.string(), entry + " " + which + " " + who);
        if (heavy && !restoreHeavyParts(&lm, *heavy))
          throw InputError(path, entry + " does not match " + who + " in the map (another number of surfaces); it "
                                     "cannot be " + (undo ? "undone" : "redone"));
        checkLocalModel(lm, descriptor, path.string(), "invalid map: ", entry + " " + which + " " + who);
        (c == 2 ? st.change.before : st.change.after) = std::move(lm);
      }
      steps.push_back(std::move(st));
    }
  }
  if (undo) std::reverse(steps.begin(), steps.end());
  rows::ModelWriter writer(db);
  if (applied) applied->clear();
  for (Step& st : steps) {
    ModelChange& c = st.change;
    if (undo) std::swap(c.before, c.after);
    applyChange(writer, c.id, c.before, c.after, st.position,
                entry + " does not match local model id " + std::to_string(c.id) + " in the map; it cannot be " +
                    (undo ? "undone" : "redone"));
    if (applied) applied->push_back(std::move(c));
  }
  sql::Statement mark = db.prepare("UPDATE edit_log SET undone = ?2 WHERE seq = ?1");
  mark.bind(1, r.seq).bind(2, undo ? 1 : 0).run();
  t.commit();
  return r;
}

std::optional<EditRecord> MapDatabase::undo(std::vector<ModelChange>* applied) {
  try {
    return impl_->walk(true, applied);
  } catch (const InputError& e) {
    if (applied) applied->clear();
    impl_->fail("cannot undo (the map is as it was)", e);
  }
}

std::optional<EditRecord> MapDatabase::redo(std::vector<ModelChange>* applied) {
  try {
    return impl_->walk(false, applied);
  } catch (const InputError& e) {
    if (applied) applied->clear();
    impl_->fail("cannot redo (the map is as it was)", e);
  }
}

std::vector<EditRecord> MapDatabase::history() const {
  std::vector<EditRecord> out;
  sql::Statement s =
      impl_->db.prepare("SELECT seq, time_utc, kind, summary, undone, undoable FROM edit_log ORDER BY seq");
  while (s.step())
    out.push_back({s.integer(0), s.text(1), s.text(2), s.text(3), s.integer(4) != 0, s.integer(5) != 0});
  return out;
}

void MapDatabase::replaceAll(const Map& map, const std::string& kind, const std::string& summary) {
  Impl& m = *impl_;
  m.requireWritable();
  checkMap(map, m.path.string(), "cannot save an invalid map: ");
  try {
    sql::Transaction t(m.db);
    rows::writeWholeMap(m.db, map, nowUtc());
    m.dropRedo();
    m.appendLog(kind, summary, false);
    t.commit();
  } catch (const InputError& e) {
    m.fail("cannot save the map (the file holds the map as it was)", e);
  }
  m.descriptor = map.descriptor;
}

std::string MapDatabase::integrityProblem() const {
  try {
    sql::Statement s = impl_->db.prepare("PRAGMA integrity_check");
    if (s.step() && s.text(0) != "ok") return "the file is damaged (" + s.text(0) + ")";
    s.reset();
    std::string blobs = rows::blobProblem(impl_->db);
    if (!blobs.empty()) return blobs;
    (void)load();  // the structure and values of every blob and row
  } catch (const InputError& e) {
    return e.problem();
  }
  return "";
}

MapDatabase::SizeReport MapDatabase::sizeReport() const {
  sql::Connection& db = impl_->db;
  SizeReport r;
  r.file_bytes = sizeOrZero(impl_->path) + sizeOrZero(sibling(impl_->path, "-wal"));
  r.models = size_t(db.scalar("SELECT count(*) FROM local_model"));
  r.feature_bytes = uint64_t(db.scalar("SELECT coalesce(sum(length(features)), 0) FROM local_model"));
  r.thumbnail_bytes = uint64_t(db.scalar("SELECT coalesce(sum(length(thumbnail_jpeg)), 0) FROM local_model"));
  r.annotation_bytes = uint64_t(
      db.scalar("SELECT coalesce(sum(length(notes) + length(edited_utc)), 0) FROM local_model") +
      db.scalar("SELECT coalesce(sum(length(tag)), 0) FROM tag") +
      db.scalar("SELECT coalesce(sum(length(label) + 1), 0) FROM feature_annotation"));
  r.log_bytes = uint64_t(db.scalar(
      "SELECT coalesce(sum(coalesce(length(before), 0) + coalesce(length(after), 0)), 0) FROM edit_change"));
  return r;
}

// ------------------------------------------------------------ whole files

void saveMapDatabase(const Map& map, const fs::path& path) {
  checkMap(map, path.string(), "cannot save an invalid map: ");
  const fs::path folder = path.parent_path();
  if (!folder.empty() && !existsNoThrow(folder))
    throw InputError(path, "cannot write: the folder " + folder.string() + " does not exist");
  const fs::path tmp = sibling(path, ".tmp");
  removeDatabaseFiles(tmp);  // a save killed before its rename leaves these
  try {
    writeNewDatabase(tmp, map, path.string());  // closed: its -wal is gone
    syncPath(tmp, O_RDONLY);
    settleOldMap(path);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw InputError(path, "cannot write: " + ec.message());
    syncPath(folder, O_RDONLY | O_DIRECTORY);
  } catch (const InputError& e) {
    removeDatabaseFiles(tmp);
    throw InputError(path, "cannot save the map (" + (existsNoThrow(path) ? std::string("the old map is untouched")
                                                                          : std::string("nothing was written")) +
                               "): " + e.problem());
  }
}

Map loadMapDatabase(const fs::path& path) { return MapDatabase::open(path, OpenMode::kReadOnly).load(); }

Map loadAnyMap(const fs::path& path) {
  char head[8] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(head, sizeof head);
  if (in.gcount() == 8 && std::memcmp(head, "FACETMAP", 8) == 0) return loadMap(path);
  return loadMapDatabase(path);  // its checks name every other case (missing, empty, foreign)
}

}  // namespace facet::maps
