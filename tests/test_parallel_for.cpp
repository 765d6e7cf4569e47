#include "parallel_for.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace bullseye {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceAndRethrowsTheFirstError) {
  for (int threads : {0, 1, 2, 7}) {
    std::vector<std::atomic<int>> hits(1000);
    parallelFor(hits.size(), threads, [&](std::size_t i) { ++hits[i]; });
    for (const auto& h : hits)
      EXPECT_EQ(h.load(), 1) << threads << " threads";
  }
  parallelFor(0, 2, [](std::size_t) { FAIL() << "no index to run"; });
  std::atomic<int> ran{0};
  EXPECT_THROW(parallelFor(100, 2,
                           [&](std::size_t i) {
                             ++ran;
                             if (i == 3)
                               throw std::runtime_error("index 3");
                             // Slow enough that the other thread cannot take every
                             // index before the error stops the hand-out.
                             std::this_thread::sleep_for(std::chrono::milliseconds(2));
                           }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 100) << "the hand-out did not stop after the error";
}

TEST(ParallelFor, NegativeThreadCountsAreRefused) {
  EXPECT_THROW(parallelFor(3, -1, [](std::size_t) {}), std::invalid_argument);
  EXPECT_THROW(parallelForBlocks(3, -2, [](std::size_t, std::size_t, int) {}),
               std::invalid_argument);
  EXPECT_EQ(resolveThreadCount(5), 5);
  EXPECT_GE(resolveThreadCount(0), 1);
}

TEST(ParallelForBlocks, CoversTheRangeInDisjointContiguousBlocksOnePerBlockIndex) {
  for (std::size_t count : {0U, 1U, 5U, 1000U}) {
    for (int threads : {1, 2, 3, 8}) {
      std::vector<std::atomic<int>> hits(count);
      std::vector<std::atomic<int>> block_calls(static_cast<std::size_t>(threads));
      parallelForBlocks(count, threads, [&](std::size_t begin, std::size_t end, int block) {
        ASSERT_GE(block, 0);
        ASSERT_LT(block, threads);
        ++block_calls[static_cast<std::size_t>(block)];
        ASSERT_LE(begin, end);
        for (std::size_t i = begin; i < end; ++i)
          ++hits[i];
      });
      for (const auto& h : hits)
        EXPECT_EQ(h.load(), 1) << count << " items, " << threads << " threads";
      for (const auto& c : block_calls)
        EXPECT_LE(c.load(), 1) << "a block index ran twice: its scratch would be shared";
    }
  }
}

}  // namespace
}  // namespace bullseye
