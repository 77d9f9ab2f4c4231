#pragma once

#include <cstddef>
#include <functional>

namespace uwsfm {

// The number of threads an option asks for: <= 0 means all hardware threads.
int EffectiveNumThreads(int num_threads);

// Runs body(i) for i in [0, count) on num_threads threads (a bounded pool: at most that many,
// each taking the next index) and rethrows the first exception. Each index runs exactly once;
// results written by index are deterministic whatever the thread count.
void ParallelFor(std::size_t count, int num_threads, const std::function<void(std::size_t)>& body);

}  // namespace uwsfm
