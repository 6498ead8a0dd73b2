#include "grasp/server/result_cache.h"

#include <condition_variable>
#include <exception>
#include <utility>

namespace grasp::server {

struct ResultCache::Flight {
  std::mutex mutex;
  std::condition_variable cv;
  bool done = false;
  CachedPtr value;
  std::optional<api::Problem> problem;
};

ResultCache::ResultCache(std::size_t max_entries, std::size_t max_bytes)
    : max_entries_(max_entries), max_bytes_(max_bytes) {}

CachedPtr ResultCache::lookup_locked(const std::string& key) {
  const auto it = entries_.find(key);
  if (it == entries_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second.lru);
  return it->second.value;
}

void ResultCache::insert_locked(const std::string& key, CachedPtr value) {
  if (max_entries_ == 0 || value->bytes > max_bytes_) return;  // could never fit
  if (entries_.count(key)) return;
  lru_.push_front(key);
  stats_.bytes += value->bytes;
  entries_.emplace(key, Entry{std::move(value), lru_.begin()});
  evict_locked();
}

void ResultCache::evict_locked() {
  while (!lru_.empty() && (entries_.size() > max_entries_ || stats_.bytes > max_bytes_)) {
    const auto it = entries_.find(lru_.back());
    stats_.bytes -= it->second.value->bytes;
    entries_.erase(it);
    lru_.pop_back();
    ++stats_.evictions;
  }
}

CachedPtr ResultCache::find(const std::string& key) {
  const std::lock_guard<std::mutex> lock(mutex_);
  return lookup_locked(key);
}

CacheStats ResultCache::stats() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  CacheStats s = stats_;
  s.entries = entries_.size();
  return s;
}

ResultCache::Outcome ResultCache::get_or_compute(const std::string& key, const Compute& compute,
                                                 Clock::time_point deadline) {
  for (;;) {
    std::shared_ptr<Flight> flight;
    bool leader = false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (CachedPtr hit = lookup_locked(key)) {
        ++stats_.hits;
        return {std::move(hit), std::nullopt, Source::kHit};
      }
      auto& slot = flights_[key];
      if (!slot) {
        slot = std::make_shared<Flight>();
        leader = true;
        ++stats_.misses;
      } else {
        ++stats_.shared;
      }
      flight = slot;
    }

    if (leader) {
      Outcome out;
      out.source = Source::kMiss;
      try {
        auto r = compute();
        if (r.ok()) {
          auto value = std::make_shared<CachedResult>();
          value->bytes = r->dump().size() + key.size();
          value->result = std::move(r).value();
          out.value = std::move(value);
        } else {
          out.problem = r.problem();
        }
      } catch (const std::exception& e) {
        out.problem =
            api::make_problem(500, "internal-error", std::string("internal error: ") + e.what());
      } catch (...) {
        out.problem = api::make_problem(500, "internal-error", "internal error: unknown exception");
      }
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (out.value) insert_locked(key, out.value);
        flights_.erase(key);
      }
      {
        const std::lock_guard<std::mutex> lock(flight->mutex);
        flight->done = true;
        flight->value = out.value;
        flight->problem = out.problem;
      }
      flight->cv.notify_all();
      return out;
    }

    std::unique_lock<std::mutex> lock(flight->mutex);
    if (!flight->cv.wait_until(lock, deadline, [&] { return flight->done; })) {
      return {nullptr,
              api::make_problem(503, "cancelled",
                                "the deadline passed while an identical request was being planned; "
                                "retry later (the result will then come from the cache) or raise "
                                "deadline_ms"),
              Source::kShared};
    }
    if (flight->value) return {flight->value, std::nullopt, Source::kShared};
    const bool leader_cancelled = flight->problem && flight->problem->status == 503;
    if (leader_cancelled && Clock::now() < deadline) continue;  // lead a new attempt
    return {nullptr, flight->problem, Source::kShared};
  }
}

}  // namespace grasp::server
