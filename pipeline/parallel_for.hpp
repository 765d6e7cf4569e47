#pragma once

#include <cstddef>
#include <functional>

namespace bullseye::pipeline {

// Runs body(0) .. body(count - 1) on up to `threads` threads (0 = all cores), each
// index exactly once, taken in order as threads free up. The first exception a body
// throws stops the hand-out of new indices and is rethrown here once all threads
// have finished. Results must go to per-index slots: which thread runs an index is
// not deterministic, what each index computes must be.
void parallelFor(std::size_t count, int threads, const std::function<void(std::size_t)>& body);

}  // namespace bullseye::pipeline
