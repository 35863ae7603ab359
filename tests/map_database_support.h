// Helpers of the map database tests: raw SQL on a file (to damage or
// inspect it behind the library's back), file snapshots, edits between two
// sample maps and running code in a forked child.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "map_samples.h"
#include "maps/map_database.h"
#include "test_support.h"

namespace facet::test {

inline std::vector<std::string> listing(const TempDir& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

inline std::string readFile(const fs::path& p) {
  const auto b = readBytes(p);
  return std::string(b.begin(), b.end());
}

// Runs `sql` on the file with a plain connection (closed afterwards, so the
// file is checkpointed and its -wal removed).
inline void sqlExec(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  const std::string msg = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << msg;
}

inline std::string sqlScalar(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string out = "(error)";
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) == SQLITE_OK && sqlite3_step(s) == SQLITE_ROW) {
      const auto* t = sqlite3_column_text(s, 0);
      out = t ? reinterpret_cast<const char*>(t) : "NULL";
    }
    sqlite3_finalize(s);
  }
  sqlite3_close(db);
  return out;
}

// XORs byte `at` of local model `id`'s blob column `column` with 0x10.
inline void flipBlobByte(const fs::path& path, const std::string& column, int id, size_t at) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  const std::string get = "SELECT " + column + " FROM local_model WHERE id = ?1";
  ASSERT_EQ(sqlite3_prepare_v2(db, get.c_str(), -1, &s, nullptr), SQLITE_OK);
  sqlite3_bind_int(s, 1, id);
  ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
  std::string blob(static_cast<const char*>(sqlite3_column_blob(s, 0)), size_t(sqlite3_column_bytes(s, 0)));
  sqlite3_finalize(s);
  ASSERT_LT(at, blob.size());
  blob[at] = char(blob[at] ^ 0x10);
  const std::string put = "UPDATE local_model SET " + column + " = ?2 WHERE id = ?1";
  ASSERT_EQ(sqlite3_prepare_v2(db, put.c_str(), -1, &s, nullptr), SQLITE_OK);
  sqlite3_bind_int(s, 1, id);
  sqlite3_bind_blob(s, 2, blob.data(), int(blob.size()), SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(s), SQLITE_DONE);
  sqlite3_finalize(s);
  sqlite3_close(db);
}

// The bytes and modification time of a file.
struct FileState {
  std::string bytes;
  int64_t mtime_ns = 0;
  bool operator==(const FileState& o) const { return bytes == o.bytes && mtime_ns == o.mtime_ns; }
};
inline FileState fileState(const fs::path& p) {
  struct stat st{};
  ::stat(p.c_str(), &st);
  return {readFile(p), int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}
inline void PrintTo(const FileState& s, std::ostream* os) {
  *os << s.bytes.size() << " bytes, mtime " << s.mtime_ns << " ns";
}

// The change of local model `id` from map `a` to map `b` (absent in one: added / removed).
inline maps::ModelChange change(const Map& a, const Map& b, int id) {
  maps::ModelChange c;
  c.id = id;
  if (const int i = a.indexOf(id); i >= 0) c.before = a.models[size_t(i)];
  if (const int i = b.indexOf(id); i >= 0) c.after = b.models[size_t(i)];
  return c;
}

inline void limitFileSize(rlim_t bytes) {
  ::signal(SIGXFSZ, SIG_IGN);
  const rlimit lim{bytes, bytes};
  ::setrlimit(RLIMIT_FSIZE, &lim);
}

// Runs `fn` in a forked child (no threads there beyond SQLite's none) and
// returns the InputError message it threw, or "(no error)" / "(crashed)".
inline std::string inChild(const std::function<void()>& fn) {
  int fds[2];
  if (::pipe(fds) != 0) return "(no pipe)";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    std::string msg = "(no error)";
    try {
      fn();
    } catch (const InputError& e) {
      msg = e.what();
    } catch (const std::exception& e) {
      msg = std::string("(other exception) ") + e.what();
    }
    (void)!::write(fds[1], msg.data(), msg.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string out;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, size_t(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? out : "(crashed) " + out;
}

}  // namespace facet::test
