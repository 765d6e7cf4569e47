#pragma once

#include <cstddef>
#include <functional>

namespace bullseye {

// The one thread pool of bullseye: every parallel loop (distance transforms, label
// reading, planning targets, experiment runs) goes through these two functions, so
// that thread counts mean the same everywhere and errors surface the same way.

// The number of worker threads a `threads` argument asks for: 0 = the hardware's
// concurrency (at least 1). Throws std::invalid_argument when negative.
int resolveThreadCount(int threads);

// Runs body(0) .. body(count - 1) on up to `threads` threads (0 = all cores), each
// index exactly once, taken in order as threads free up. The first exception a body
// throws stops the hand-out of new indices and is rethrown here once all threads
// have finished. Results must go to per-index slots: which thread runs an index is
// not deterministic, what each index computes must be.
// Throws std::invalid_argument for a negative `threads`.
void parallelFor(std::size_t count, int threads, const std::function<void(std::size_t)>& body);

// Runs work(begin, end, block) over [0, count) split into at most `threads`
// contiguous blocks (block in [0, blocks)), each block by exactly one call on its own
// thread, so per-block scratch space indexed by `block` is never shared. A result that
// depends only on the item is the same for every thread count. Errors as parallelFor.
void parallelForBlocks(std::size_t count, int threads,
                       const std::function<void(std::size_t, std::size_t, int)>& work);

}  // namespace bullseye
