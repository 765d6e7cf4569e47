#pragma once

#include <cstddef>
#include <vector>

namespace bullseye {

// Volumes run to hundreds of MB, and fresh memory faults in a 4 KB page at a time: on
// the virtual machines bullseye runs on, page faults took half of a cold ingest of a
// Med-RAD lung. Where the kernel offers transparent huge pages on request (Linux,
// "madvise" mode, the Debian default), asking for them on large buffers before they
// are first touched cuts the faults 512-fold. Only speed depends on it, never a value.

// Asks for huge pages over the whole pages inside [data, data + bytes); a no-op for
// buffers under a few MB, on other systems, and when the kernel declines.
void adviseHugePages(const void* data, std::size_t bytes);

// Even as huge pages, the first touch of fresh memory costs about 1 s per 400 MB on
// those machines (the host backs each page as the guest first writes it), and one
// thread writing a new buffer pays all of it. Faulting the pages of
// [data, data + bytes) in from every core first (Linux >= 5.14,
// MADV_POPULATE_WRITE) halves that on two cores; the contents are unchanged. A no-op
// for buffers under tens of MB, on other systems, and when the kernel declines.
void prefaultInParallel(const void* data, std::size_t bytes);

// A vector of n copies of `fill` whose memory was advised and faulted in (from every
// core) before it was written.
template <typename T>
std::vector<T> largeVector(std::size_t n, const T& fill = T{}) {
  std::vector<T> v;
  v.reserve(n);
  adviseHugePages(v.data(), n * sizeof(T));
  prefaultInParallel(v.data(), n * sizeof(T));
  v.resize(n, fill);
  return v;
}

}  // namespace bullseye
