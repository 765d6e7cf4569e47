#pragma once

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace bullseye {

// The number of worker threads a `threads` argument asks for: 0 = the hardware's
// concurrency (at least 1). Throws std::invalid_argument when negative.
inline int resolveThreadCount(int threads) {
  if (threads < 0) {
    throw std::invalid_argument("thread count must be >= 0 (0 = all cores), got " +
                                std::to_string(threads));
  }
  if (threads > 0)
    return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// Runs work(begin, end, worker) over [0, count) split into one contiguous block per
// worker (worker in [0, workers)). Each item is processed by exactly one call, so a
// result that depends only on the item is the same for every thread count. The
// work must not throw: allocate what it needs before calling this.
template <typename Work>
void parallelForBlocks(std::size_t count, int workers, const Work& work) {
  const std::size_t used = std::min<std::size_t>(static_cast<std::size_t>(std::max(workers, 1)),
                                                 std::max<std::size_t>(count, 1));
  if (used <= 1) {
    work(std::size_t{0}, count, 0);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(used - 1);
  const auto blockBegin = [&](std::size_t w) { return count * w / used; };
  for (std::size_t w = 1; w < used; ++w) {
    pool.emplace_back([&, w] { work(blockBegin(w), blockBegin(w + 1), static_cast<int>(w)); });
  }
  work(blockBegin(0), blockBegin(1), 0);
  for (auto& thread : pool)
    thread.join();
}

}  // namespace bullseye
