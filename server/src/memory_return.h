#pragma once
// Private: gives the heap pages that finished sweeps and evicted cache entries freed back to the
// operating system.
//
// glibc's malloc keeps freed memory inside its arenas (one per busy thread, up to 8 per core) and
// returns only the top of each heap. A graspd that plans thousands of distinct contours frees a
// sweep's images and maps and evicts cached texts all the time, in many threads: with a 64 MB
// cache, 4 000 plans leave 263 MB resident without a trim and 153 MB after malloc_trim(0)
// (bench/rss_plans.py; docs/operations.md, memory). MemoryReturn calls
// malloc_trim(0) after enough was freed, from the thread that finished a sweep, one thread at a
// time.

#include <atomic>
#include <cstdint>

namespace grasp::server::detail {

class MemoryReturn {
 public:
  /// Trims after every_bytes of cache evictions or every_sweeps sweeps since the last trim
  /// (0 turns that rule off; both 0: never).
  MemoryReturn(std::uint64_t every_bytes, unsigned every_sweeps)
      : every_bytes_(every_bytes), every_sweeps_(every_sweeps) {}
  /// After a computed plan: evicted_total is the cache's cumulative evicted bytes.
  void after_sweep(std::uint64_t evicted_total);
  std::uint64_t trims() const { return trims_.load(std::memory_order_relaxed); }
  /// Time spent in malloc_trim, in all (µs).
  std::uint64_t trim_micros() const { return micros_.load(std::memory_order_relaxed); }

 private:
  const std::uint64_t every_bytes_;
  const unsigned every_sweeps_;
  std::atomic<unsigned> sweeps_{0};
  std::atomic<std::uint64_t> evicted_at_trim_{0};
  std::atomic<bool> busy_{false};
  std::atomic<std::uint64_t> trims_{0};
  std::atomic<std::uint64_t> micros_{0};
};

/// Caps glibc's malloc arenas (M_ARENA_MAX) unless MALLOC_ARENA_MAX is set in the environment:
/// fewer arenas hold less freed memory. Call before any thread starts.
void cap_malloc_arenas(int arenas);

}  // namespace grasp::server::detail
