// parallelFor: every item once, on the requested threads, and the first
// exception a body throws reaches the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <stdexcept>
#include <vector>

#include "core/parallel.h"

using facet::parallelFor;

TEST(ParallelFor, EveryItemExactlyOnce) {
  for (int threads : {1, 2, 5}) {
    std::vector<std::atomic<int>> seen(1000);
    std::atomic<int> max_worker{0};
    parallelFor(seen.size(), threads, [&](size_t i, int worker) {
      ++seen[i];
      int m = max_worker;
      while (worker > m && !max_worker.compare_exchange_weak(m, worker)) {
      }
    });
    for (const auto& s : seen) ASSERT_EQ(s.load(), 1);
    EXPECT_LT(max_worker.load(), threads);
  }
  parallelFor(0, 2, [](size_t, int) { FAIL() << "no items, no calls"; });
}

TEST(ParallelFor, RethrowsTheFirstExceptionAndStops) {
  std::atomic<int> calls{0};
  // Items take a little time, so that the other worker cannot finish them
  // all before the exception is seen even when the thrower is descheduled
  // (trivial items made this flaky on a loaded machine).
  EXPECT_THROW(parallelFor(20000, 2,
                           [&](size_t i, int) {
                             ++calls;
                             if (i == 10) throw std::runtime_error("item 10");
                             std::this_thread::sleep_for(std::chrono::microseconds(1));
                           }),
               std::runtime_error);
  EXPECT_LT(calls.load(), 20000);  // the rest was skipped
}
