#include "memory_return.h"

#include <malloc.h>

#include <chrono>
#include <cstdlib>

namespace grasp::server::detail {

void MemoryReturn::after_sweep(std::uint64_t evicted_total) {
  const unsigned sweeps = sweeps_.fetch_add(1, std::memory_order_relaxed) + 1;
  const std::uint64_t evicted = evicted_total - evicted_at_trim_.load(std::memory_order_relaxed);
  const bool due = (every_bytes_ > 0 && evicted >= every_bytes_) ||
                   (every_sweeps_ > 0 && sweeps >= every_sweeps_);
  if (!due || busy_.exchange(true, std::memory_order_acquire)) return;
  sweeps_.store(0, std::memory_order_relaxed);
  evicted_at_trim_.store(evicted_total, std::memory_order_relaxed);
  const auto t0 = std::chrono::steady_clock::now();
  malloc_trim(0);
  const auto us =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  micros_.fetch_add(static_cast<std::uint64_t>(us), std::memory_order_relaxed);
  trims_.fetch_add(1, std::memory_order_relaxed);
  busy_.store(false, std::memory_order_release);
}

void cap_malloc_arenas(int arenas) {
  if (std::getenv("MALLOC_ARENA_MAX") == nullptr) mallopt(M_ARENA_MAX, arenas);
}

}  // namespace grasp::server::detail
