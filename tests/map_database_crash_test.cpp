// Crash safety of the map database: a child process edits or saves a map in
// a loop and is killed with SIGKILL after a random delay; the map left
// behind must pass the integrity check and be exactly one of the states the
// child committed, never a mix.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <random>
#include <thread>

#include "map_database_support.h"
#include "maps/map_database.h"
#include "maps/map_file_format.h"

namespace facet::maps {
namespace {

using namespace facet::test;

// Maps A and B differ in names and counts; A2 is A with local model 0 renamed.
struct States {
  Map a, a2, b;
  States() : a(randomMap(3, 21)), b(randomMap(5, 22)) {
    for (auto& lm : a.models) lm.name = "A" + std::to_string(lm.id);
    for (auto& lm : b.models) lm.name = "B" + std::to_string(lm.id);
    a2 = a;
    a2.models[0].name = "A0 renamed";
    a2.models[0].edited_utc = "2026-12-18T14:20:00Z";
  }
  // "A", "A2", "B" or "" (none of them).
  std::string which(const Map& m) const {
    const std::string bytes = format::encodeMapUnchecked(m);
    if (bytes == format::encodeMapUnchecked(a)) return "A";
    if (bytes == format::encodeMapUnchecked(a2)) return "A2";
    if (bytes == format::encodeMapUnchecked(b)) return "B";
    return "";
  }
};

// Forks `work` (which loops), kills it `delay` after it called ready() and
// reaps it. Timing from ready(), not from fork(): a slow start (a sanitizer
// build, a busy machine) would otherwise eat the whole delay.
void killAfter(std::chrono::microseconds delay, const std::function<void(const std::function<void()>& ready)>& work) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    try {
      work([&] {
        (void)!::write(fds[1], "r", 1);
        ::close(fds[1]);
      });
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  char c;
  const bool started = ::read(fds[0], &c, 1) == 1;  // 0: the child ended without ready()
  ::close(fds[0]);
  if (started) std::this_thread::sleep_for(delay);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  // Exit code 3: the child hit an error, which no kill should cause.
  ASSERT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << "the child failed before it was killed";
  ASSERT_TRUE(started) << "the child ended before it began to write";
}

bool runFor(std::chrono::steady_clock::time_point start, double seconds) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds;
}

TEST(MapDatabaseCrash, KilledDuringEditsLeavesACommittedState) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  const States s;
  saveMapDatabase(s.a, path);
  std::mt19937 rng(20261218);
  std::uniform_int_distribution<int> delay_us(0, 50000);
  std::map<std::string, int> seen;
  for (int trial = 0; trial < 50; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    killAfter(std::chrono::microseconds(delay_us(rng)), [&](const std::function<void()>& ready) {
      MapDatabase db = MapDatabase::open(path);
      ready();
      const auto start = std::chrono::steady_clock::now();
      while (runFor(start, 5)) {  // bounded, should the kill never come
        db.replaceAll(s.a, "save", "A");
        db.commitEdit("rename", "renamed A0", {change(s.a, s.a2, 0)});
        db.undo();
        db.redo();
        db.replaceAll(s.b, "save", "B");
      }
    });
    MapDatabase db = MapDatabase::open(path);
    ASSERT_EQ(db.integrityProblem(), "");
    const std::string state = s.which(db.load());
    ASSERT_NE(state, "") << "the map is none of the committed states";
    ++seen[state];
  }
  for (const auto& [state, n] : seen) std::cout << "state " << state << ": " << n << " trials\n";
  EXPECT_GE(seen.size(), 2u) << "the kills all hit the same state: the test did not exercise anything";
}

TEST(MapDatabaseCrash, KilledDuringSaveLeavesTheOldOrTheNewMap) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  const States s;
  saveMapDatabase(s.a, path);
  std::mt19937 rng(1812);
  // A whole save (a new file, several fsyncs, a rename) takes tens of ms:
  // a longer range reaches past its rename too.
  std::uniform_int_distribution<int> delay_us(0, 150000);
  std::map<std::string, int> seen;
  for (int trial = 0; trial < 30; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    killAfter(std::chrono::microseconds(delay_us(rng)), [&](const std::function<void()>& ready) {
      ready();
      const auto start = std::chrono::steady_clock::now();
      while (runFor(start, 5)) {
        saveMapDatabase(s.b, path);
        saveMapDatabase(s.a, path);
      }
    });
    {
      MapDatabase db = MapDatabase::open(path, OpenMode::kReadOnly);
      ASSERT_EQ(db.integrityProblem(), "");
      const std::string state = s.which(db.load());
      ASSERT_TRUE(state == "A" || state == "B") << "PATH holds neither the old nor the new map";
      ++seen[state];
    }
  }
  for (const auto& [state, n] : seen) std::cout << "state " << state << ": " << n << " trials\n";
  EXPECT_EQ(seen.size(), 2u) << "the kills all hit the same state: the test did not exercise anything";
  // A later save copes with whatever the kills left (PATH.tmp and its -wal).
  saveMapDatabase(s.b, path);
  EXPECT_EQ(s.which(loadMapDatabase(path)), "B");
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
}

}  // namespace
}  // namespace facet::maps
