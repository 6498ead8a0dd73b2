#pragma once
/// The results cache: RESULTs in the canonical frame (api::plan_prepared), keyed on contour_hash
/// (canonical contour + effective parameters + algorithm version), LRU, bounded in entries and
/// in bytes (the size of the result's JSON text), thread-safe, with single flight: concurrent
/// requests for one key run one computation, the followers wait for the leader's answer.
///
/// Failures are not cached. A follower whose leader was cancelled (503: the leader's deadline)
/// tries again, as the new leader, while its own deadline allows.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_map>

#include "grasp/api/problem.h"

namespace grasp::server {

struct CachedResult {
  nlohmann::json result;  ///< canonical frame
  std::size_t bytes = 0;  ///< result.dump().size() + key size: what counts against the bound
};
using CachedPtr = std::shared_ptr<const CachedResult>;

struct CacheStats {
  std::uint64_t hits = 0;       ///< found stored
  std::uint64_t misses = 0;     ///< computed (this request led the single flight)
  std::uint64_t shared = 0;     ///< waited for another request's computation of the same key
  std::uint64_t evictions = 0;  ///< entries dropped to stay within the bounds
  std::size_t entries = 0;
  std::size_t bytes = 0;
};

class ResultCache {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Source { kHit, kMiss, kShared };
  struct Outcome {
    CachedPtr value;                      ///< set when ok
    std::optional<api::Problem> problem;  ///< set when not
    Source source = Source::kMiss;
  };
  using Compute = std::function<api::ApiResult<nlohmann::json>()>;

  ResultCache(std::size_t max_entries, std::size_t max_bytes);

  /// The stored result for key, or the result of compute() (run on this thread when this call
  /// leads), stored if it fits. Followers wait at most until deadline (then 503 cancelled).
  Outcome get_or_compute(const std::string& key, const Compute& compute,
                         Clock::time_point deadline);
  /// The stored result, or null; touches it as most recently used. Counts nothing.
  CachedPtr find(const std::string& key);
  CacheStats stats() const;

 private:
  struct Entry {
    CachedPtr value;
    std::list<std::string>::iterator lru;
  };
  struct Flight;

  CachedPtr lookup_locked(const std::string& key);
  void insert_locked(const std::string& key, CachedPtr value);
  void evict_locked();

  const std::size_t max_entries_;
  const std::size_t max_bytes_;
  mutable std::mutex mutex_;
  std::list<std::string> lru_;  ///< most recent first
  std::unordered_map<std::string, Entry> entries_;
  std::unordered_map<std::string, std::shared_ptr<Flight>> flights_;
  CacheStats stats_;
};

}  // namespace grasp::server
