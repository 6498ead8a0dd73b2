#include "exact_bodies.h"

namespace grasp::server::detail {

ExactBodies::EntryPtr ExactBodies::find(const std::string& key) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = map_.find(key);
  if (it == map_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second.second);
  return it->second.first;
}

void ExactBodies::put(const std::string& key, EntryPtr entry) {
  if (max_entries_ == 0) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = map_.find(key); it != map_.end()) {
    it->second.first = std::move(entry);
    lru_.splice(lru_.begin(), lru_, it->second.second);
    return;
  }
  lru_.push_front(key);
  map_.emplace(key, std::make_pair(std::move(entry), lru_.begin()));
  while (map_.size() > max_entries_) {
    map_.erase(lru_.back());
    lru_.pop_back();
  }
}

}  // namespace grasp::server::detail
