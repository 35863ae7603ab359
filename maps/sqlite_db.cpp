#include "maps/sqlite_db.h"

#include <cctype>
#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace facet::maps::sql {

std::string describe(sqlite3* db, int rc) {
  const std::string msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  const int err = db ? sqlite3_system_errno(db) : 0;
  switch (rc & 0xFF) {
    case SQLITE_FULL:
      return "the disk is full";
    case SQLITE_IOERR:
      // A full disk shows as ENOSPC, a file-size limit (RLIMIT_FSIZE) as
      // EFBIG; the errno is often gone by the time SQLite has rolled back.
      if (err == ENOSPC) return "the disk is full";
      if (rc == SQLITE_IOERR_WRITE || rc == SQLITE_IOERR_FSYNC || rc == SQLITE_IOERR_TRUNCATE ||
          rc == SQLITE_IOERR_SHMSIZE)
        return std::string("writing to the disk failed (") +
               (err ? std::strerror(err) : "is it full, or over a file-size limit?") + ")";
      return std::string("the disk failed to read or write (") + (err ? std::strerror(err) : msg.c_str()) + ")";
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return "the file is damaged (" + msg + ")";
    case SQLITE_READONLY:
      return "the file cannot be written (" + msg + ")";
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return "the map is locked by another program";
    case SQLITE_CANTOPEN:
      return "cannot open the file (" + msg + (err ? std::string(": ") + std::strerror(err) : "") + ")";
    case SQLITE_CONSTRAINT:
      return "a value breaks the database's rules (" + msg + ")";
    default:
      return msg;
  }
}

Statement::Statement(sqlite3* db, const char* sql, const std::string& where) : db_(db), where_(where) {
  const int rc = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  if (rc != SQLITE_OK) throw InputError(where_, describe(db_, rc));
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

namespace {
void check(sqlite3* db, int rc, const std::string& where) {
  if (rc != SQLITE_OK) throw InputError(where, describe(db, rc));
}
}  // namespace

Statement& Statement::bind(int i, int64_t v) {
  check(db_, sqlite3_bind_int64(stmt_, i, v), where_);
  return *this;
}
Statement& Statement::bindDouble(int i, double v) {
  check(db_, sqlite3_bind_double(stmt_, i, v), where_);
  return *this;
}
Statement& Statement::bindText(int i, std::string_view v) {
  check(db_, sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8), where_);
  return *this;
}
Statement& Statement::bindBlob(int i, std::string_view v) {
  // A zero-length blob, not NULL, for an empty value (data() may be null).
  check(db_, sqlite3_bind_blob64(stmt_, i, v.empty() ? "" : v.data(), v.size(), SQLITE_TRANSIENT), where_);
  return *this;
}
Statement& Statement::bindNull(int i) {
  check(db_, sqlite3_bind_null(stmt_, i), where_);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string problem = describe(db_, rc);
  sqlite3_reset(stmt_);
  throw InputError(where_, problem);
}

void Statement::run() {
  step();
  reset();
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::isNull(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
int64_t Statement::integer(int c) const { return sqlite3_column_int64(stmt_, c); }
double Statement::real(int c) const { return sqlite3_column_double(stmt_, c); }
std::string Statement::text(int c) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, c));
  return p ? std::string(p, size_t(sqlite3_column_bytes(stmt_, c))) : std::string();
}
std::string_view Statement::blob(int c) const {
  const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, c));
  return p ? std::string_view(p, size_t(sqlite3_column_bytes(stmt_, c))) : std::string_view();
}

Connection::Connection(const std::string& uri, int flags, const std::string& where) : where_(where) {
  const int rc = sqlite3_open_v2(uri.c_str(), &db_, flags | SQLITE_OPEN_URI, nullptr);
  if (rc != SQLITE_OK) {
    const std::string problem = describe(db_, rc);
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw InputError(where_, problem);
  }
  sqlite3_extended_result_codes(db_, 1);
}

Connection& Connection::operator=(Connection&& o) noexcept {
  if (this != &o) {
    close();
    db_ = o.db_;
    where_ = std::move(o.where_);
    o.db_ = nullptr;
  }
  return *this;
}

Connection::~Connection() { close(); }

void Connection::close() {
  if (db_) sqlite3_close_v2(db_);
  db_ = nullptr;
}

void Connection::exec(const char* sql) {
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) fail(rc, "");
}

int64_t Connection::scalar(const char* sql) {
  Statement s = prepare(sql);
  if (!s.step()) throw InputError(where_, std::string("no result from ") + sql);
  return s.integer(0);
}

void Connection::fail(int rc, const std::string& doing) const {
  throw InputError(where_, doing.empty() ? describe(db_, rc) : doing + ": " + describe(db_, rc));
}

Transaction::Transaction(Connection& c) : c_(c) { c_.exec("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  // After a failed statement SQLite may have rolled back already; a second
  // ROLLBACK then fails harmlessly.
  if (!done_) sqlite3_exec(c_.get(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  c_.exec("COMMIT");
  done_ = true;
}

std::string fileUri(const std::filesystem::path& path, const std::string& query) {
  const std::string p = std::filesystem::absolute(path).lexically_normal().string();
  static const char kHex[] = "0123456789ABCDEF";
  std::string uri = "file:";
  for (unsigned char c : p) {
    // Unreserved characters and '/' stay; '?', '#', '%' and the rest are escaped.
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~')
      uri += char(c);
    else
      uri += '%', uri += kHex[c >> 4], uri += kHex[c & 15];
  }
  return query.empty() ? uri : uri + "?" + query;
}

}  // namespace facet::maps::sql
