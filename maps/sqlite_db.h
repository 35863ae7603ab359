// A thin RAII layer over the SQLite C API for the map database: one
// connection, prepared statements, and SQLite's result codes turned into
// InputError(path, problem) sentences a user can act on. Internal to
// facet_maps (core never sees SQLite).
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace facet::maps::sql {

// What a failed call means for the user: "the disk is full", "the file is
// damaged (database disk image is malformed)", ...
std::string describe(sqlite3* db, int rc);

class Statement {
 public:
  Statement(sqlite3* db, const char* sql, const std::string& where);
  Statement(Statement&& o) noexcept : db_(o.db_), stmt_(o.stmt_), where_(std::move(o.where_)) { o.stmt_ = nullptr; }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Parameters count from 1, columns from 0 (as in SQLite).
  Statement& bind(int i, int64_t v);
  Statement& bindDouble(int i, double v);
  Statement& bindText(int i, std::string_view v);
  Statement& bindBlob(int i, std::string_view v);
  Statement& bindNull(int i);
  // true: a row is there; false: done. Throws InputError(where, ...) on failure.
  bool step();
  // step() that must finish without a row (INSERT, UPDATE, DELETE), then reset.
  void run();
  void reset();

  bool isNull(int c) const;
  int64_t integer(int c) const;
  double real(int c) const;
  std::string text(int c) const;
  std::string_view blob(int c) const;  // valid until the next step/reset

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string where_;
};

class Connection {
 public:
  // `uri` as sqlite3_open_v2 takes it with SQLITE_OPEN_URI; `where` names
  // the file in errors.
  Connection() = default;  // none yet
  Connection(const std::string& uri, int flags, const std::string& where);
  explicit Connection(sqlite3* adopted, const std::string& where) : db_(adopted), where_(where) {}
  Connection(Connection&& o) noexcept : db_(o.db_), where_(std::move(o.where_)) { o.db_ = nullptr; }
  Connection& operator=(Connection&& o) noexcept;
  Connection(const Connection&) = delete;
  ~Connection();

  sqlite3* get() const { return db_; }
  const std::string& where() const { return where_; }
  void exec(const char* sql);
  Statement prepare(const char* sql) const { return Statement(db_, sql, where_); }
  // One integer from a query such as "PRAGMA user_version".
  int64_t scalar(const char* sql);
  [[noreturn]] void fail(int rc, const std::string& doing) const;

  // Gives up the handle without closing it.
  sqlite3* release() {
    sqlite3* d = db_;
    db_ = nullptr;
    return d;
  }
  // Closes now (errors ignored); the destructor does the same.
  void close();

 private:
  sqlite3* db_ = nullptr;
  std::string where_;
};

// One transaction: BEGIN IMMEDIATE now, ROLLBACK unless commit() ran.
class Transaction {
 public:
  explicit Transaction(Connection& c);
  Transaction(const Transaction&) = delete;
  ~Transaction();
  void commit();

 private:
  Connection& c_;
  bool done_ = false;
};

// "file:/abs/path?query" with the path percent-encoded where URIs need it.
std::string fileUri(const std::filesystem::path& path, const std::string& query);

}  // namespace facet::maps::sql
