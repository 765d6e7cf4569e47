#include "large_buffer.hpp"

#include <algorithm>
#include <cstdint>
#include <system_error>
#include <thread>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace bullseye {

namespace {

struct PageRange {
  std::uintptr_t first = 0;
  std::uintptr_t last = 0;  // one past the last whole page
};

// The whole pages of `page` bytes inside [data, data + bytes).
PageRange wholePages(const void* data, std::size_t bytes, std::uintptr_t page) {
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  PageRange r;
  r.first = (begin + page - 1) / page * page;
  r.last = (begin + bytes) / page * page;
  return r;
}

}  // namespace

void adviseHugePages(const void* data, std::size_t bytes) {
#if defined(MADV_HUGEPAGE)
  constexpr std::size_t kWorthIt = std::size_t{8} << 20;  // several huge pages
  if (data == nullptr || bytes < kWorthIt)
    return;
  const PageRange r = wholePages(data, bytes, static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE)));
  if (r.last > r.first)
    madvise(reinterpret_cast<void*>(r.first), r.last - r.first, MADV_HUGEPAGE);  // advice only
#else
  (void)data;
  (void)bytes;
#endif
}

void prefaultInParallel(const void* data, std::size_t bytes) {
#if defined(__linux__)
#ifndef MADV_POPULATE_WRITE
  constexpr int MADV_POPULATE_WRITE = 23;  // Linux 5.14; older headers lack the name
#endif
  // Below this, starting threads costs more than the faults they share.
  constexpr std::size_t kWorthIt = std::size_t{32} << 20;
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  const unsigned cores = std::min(8U, std::max(1U, std::thread::hardware_concurrency()));
  if (data == nullptr || bytes < kWorthIt || cores < 2)
    return;
  const PageRange r = wholePages(data, bytes, static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE)));
  // Pieces a multiple of a huge page long: at most the huge pages at their seams are
  // faulted by two threads.
  const std::uintptr_t piece = ((r.last - r.first) / cores + kHugePage - 1) / kHugePage * kHugePage;
  auto populate = [](std::uintptr_t from, std::uintptr_t to) {
    if (to > from)
      madvise(reinterpret_cast<void*>(from), to - from, MADV_POPULATE_WRITE);  // speed only
  };
  std::vector<std::thread> helpers;
  helpers.reserve(cores - 1);  // no reallocation once threads run
  try {
    for (unsigned c = 1; c < cores; ++c) {
      const std::uintptr_t from = std::min(r.last, r.first + c * piece);
      helpers.emplace_back(populate, from, std::min(r.last, from + piece));
    }
  } catch (const std::system_error&) {
    // No thread to spare: the pieces not handed out fault in on their first write.
  }
  populate(r.first, std::min(r.last, r.first + piece));
  for (std::thread& t : helpers)
    t.join();
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace bullseye
