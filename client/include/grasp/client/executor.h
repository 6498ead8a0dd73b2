#pragma once
/// A std::thread parallel_for for grasp::Executor: body(k) runs exactly once for every k, so
/// results do not depend on the thread count (the core guarantees that for such executors).

#include "grasp/core/search.h"

namespace grasp::client {

/// std::thread::hardware_concurrency(), at least 1.
unsigned default_threads();

/// Runs body(0..n-1) on up to `threads` threads (the calling thread is one of them); threads <= 1
/// runs serially. An exception thrown by body is rethrown on the calling thread after all
/// threads have stopped (the remaining indices are skipped).
Executor thread_executor(unsigned threads);

}  // namespace grasp::client
