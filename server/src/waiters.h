#pragma once
// Waiters counts the requests that wait on one single-flight sweep (ResultCache), so a sweep is
// cancelled only when none of them has a client left to answer (client_watch.h).

#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

namespace grasp::server::detail {

/// Requests waiting on the sweep of a key (the contour hash), including its leader.
class Waiters {
 public:
  class Guard {
   public:
    Guard(Waiters& owner, std::string key) : owner_(owner), key_(std::move(key)) {}
    ~Guard() { owner_.leave(key_); }
    Guard(const Guard&) = delete;
    Guard& operator=(const Guard&) = delete;

   private:
    Waiters& owner_;
    std::string key_;
  };
  /// Counts this request as waiting for key until the guard goes.
  std::unique_ptr<Guard> join(const std::string& key);
  std::size_t count(const std::string& key) const;

 private:
  void leave(const std::string& key);
  mutable std::mutex mutex_;
  std::unordered_map<std::string, std::size_t> count_;
};

}  // namespace grasp::server::detail
