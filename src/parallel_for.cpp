#include "parallel_for.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace bullseye {

int resolveThreadCount(int threads) {
  if (threads < 0) {
    throw std::invalid_argument("thread count must be >= 0 (0 = all cores), got " +
                                std::to_string(threads));
  }
  if (threads > 0)
    return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void parallelFor(std::size_t count, int threads, const std::function<void(std::size_t)>& body) {
  const std::size_t workers = std::max<std::size_t>(
      1, std::min(static_cast<std::size_t>(resolveThreadCount(threads)), count));
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&] {
    for (std::size_t i = next++; i < count; i = next++) {
      try {
        body(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error)
          error = std::current_exception();
        next = count;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t t = 1; t < workers; ++t)
    pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool)
    t.join();
  if (error)
    std::rethrow_exception(error);
}

void parallelForBlocks(std::size_t count, int threads,
                       const std::function<void(std::size_t, std::size_t, int)>& work) {
  const std::size_t blocks = std::min(static_cast<std::size_t>(resolveThreadCount(threads)),
                                      std::max<std::size_t>(count, 1));
  const auto blockBegin = [&](std::size_t b) { return count * b / blocks; };
  // One block per thread: parallelFor then runs each block on a thread of its own.
  parallelFor(blocks, static_cast<int>(blocks),
              [&](std::size_t b) { work(blockBegin(b), blockBegin(b + 1), static_cast<int>(b)); });
}

}  // namespace bullseye
