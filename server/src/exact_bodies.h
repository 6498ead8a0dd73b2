#pragma once
// Byte-identical image bodies: what decoding and preparing one gave, by the SHA-256 of its bytes
// and of the query and media type that shape the answer, so that a repeat is answered without
// decoding (and a similar hit's repeat with the answer it got).

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>
#include <utility>

#include "grasp/api/plan_input.h"
#include "grasp/server/prepared_plans.h"

namespace grasp::server::detail {

/// LRU, bounded in entries (each holds a prepared plan and an outline, never the image).
/// Thread-safe.
class ExactBodies {
 public:
  struct Entry {
    PreparedPlans::EntryPtr prepared;
    api::DecodedImage image;
    /// A similar hit's answer without its per-request fields (timing_ms, cache, request_id);
    /// null until the body got one.
    std::shared_ptr<const nlohmann::json> similar;
  };
  using EntryPtr = std::shared_ptr<const Entry>;

  explicit ExactBodies(std::size_t max_entries) : max_entries_(max_entries) {}
  EntryPtr find(const std::string& key);
  /// Adds or replaces key's entry.
  void put(const std::string& key, EntryPtr entry);

 private:
  const std::size_t max_entries_;
  std::mutex mutex_;
  std::list<std::string> lru_;  ///< most recent first
  std::unordered_map<std::string, std::pair<EntryPtr, std::list<std::string>::iterator>> map_;
};

}  // namespace grasp::server::detail
