// ParallelFor: every share runs once, on any number of threads, nested or
// from several threads at once, and a share's exception reaches the caller.
#include "avdet/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace avdet {
namespace {

TEST(ParallelFor, EveryShareRunsOnceWhateverTheThreads) {
  for (const size_t shares : {size_t{0}, size_t{1}, size_t{2}, size_t{7}, size_t{1000}}) {
    for (const int threads : {0, 1, 2, 3, 8}) {
      std::vector<std::atomic<int>> runs(shares);
      ParallelFor(shares, threads, [&](size_t s) { runs[s].fetch_add(1); });
      for (size_t s = 0; s < shares; ++s) EXPECT_EQ(runs[s].load(), 1) << shares << " shares, " << threads << " threads";
    }
  }
}

TEST(ParallelFor, JobsAfterAPauseStillGetTheirShares) {
  // The helpers sleep after a while without work; a job after that still runs whole.
  for (int round = 0; round < 3; ++round) {
    std::atomic<int> sum{0};
    ParallelFor(64, 2, [&](size_t s) { sum.fetch_add(static_cast<int>(s)); });
    EXPECT_EQ(sum.load(), 63 * 64 / 2);
    std::this_thread::sleep_for(std::chrono::milliseconds(round == 1 ? 60 : 1));
  }
}

TEST(ParallelFor, NestedAndConcurrentCallsRunTheirOwnShares) {
  std::atomic<int> inner{0};
  ParallelFor(4, 2, [&](size_t) { ParallelFor(10, 2, [&](size_t) { inner.fetch_add(1); }); });
  EXPECT_EQ(inner.load(), 40);
  std::atomic<int> total{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c) {
    callers.emplace_back([&] {
      for (int j = 0; j < 20; ++j) ParallelFor(16, 3, [&](size_t) { total.fetch_add(1); });
    });
  }
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(total.load(), 4 * 20 * 16);
}

TEST(ParallelFor, TheLowestFailingSharesExceptionReachesTheCaller) {
  std::atomic<int> ran{0};
  try {
    ParallelFor(50, 2, [&](size_t s) {
      ran.fetch_add(1);
      if (s == 31 || s == 17) throw std::runtime_error("share " + std::to_string(s));
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "share 17");
  }
  EXPECT_EQ(ran.load(), 50);  // every share still ran
}

}  // namespace
}  // namespace avdet
