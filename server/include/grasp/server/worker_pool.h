#pragma once
/// The sweep worker pool (apart from the HTTP threads) and its admission control.
///
/// WorkerPool::parallel_for(n, body) spreads body(0..n-1) over the workers and waits: each index
/// runs exactly once, so the core's results are bit-identical for any worker count. Concurrent
/// calls share the workers first come, first served.
///
/// Admission bounds the sweeps queued + running: try_admit() either hands out a ticket at once
/// or refuses at once (the caller answers 503 / 429 + Retry-After); nothing waits unboundedly.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "grasp/core/search.h"

namespace grasp::server {

class WorkerPool {
 public:
  explicit WorkerPool(unsigned threads);
  ~WorkerPool();  ///< finishes queued tasks, joins
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Runs body(k) for every k in [0, n) exactly once on the workers; returns when all are done.
  /// If a body throws, the remaining indices are skipped and the first exception is rethrown
  /// here. Must not be called from a worker thread (it would wait on itself).
  void parallel_for(std::size_t n, const std::function<void(std::size_t)>& body);
  /// parallel_for as a grasp::Executor; the pool must outlive it.
  Executor executor();

  unsigned threads() const { return static_cast<unsigned>(threads_.size()); }
  /// parallel_for calls that have started on a worker and not yet returned.
  std::size_t running_batches() const { return running_batches_.load(); }

 private:
  struct Batch;
  void enqueue(std::function<void()> task);
  void work();

  std::vector<std::thread> threads_;
  std::deque<std::function<void()>> tasks_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::atomic<std::size_t> running_batches_{0};
};

/// Bounded admission of sweeps: at most `capacity` tickets out at once, and at most
/// `per_client` (0: no limit) for one client address.
class Admission {
 public:
  enum class Refusal { kNone, kFull, kClientLimit };

  class Ticket {
   public:
    Ticket() = default;
    Ticket(Ticket&& other) noexcept;
    Ticket& operator=(Ticket&& other) noexcept;
    Ticket(const Ticket&) = delete;
    Ticket& operator=(const Ticket&) = delete;
    ~Ticket();
    explicit operator bool() const { return owner_ != nullptr; }
    Refusal refusal() const { return refusal_; }

   private:
    friend class Admission;
    Ticket(Admission* owner, std::string client) : owner_(owner), client_(std::move(client)) {}
    explicit Ticket(Refusal r) : refusal_(r) {}
    void release();
    Admission* owner_ = nullptr;
    std::string client_;
    Refusal refusal_ = Refusal::kNone;
  };

  Admission(std::size_t capacity, std::size_t per_client);
  /// A ticket at once, or an empty ticket whose refusal() says why. Never waits.
  Ticket try_admit(const std::string& client);
  std::size_t admitted() const;
  std::size_t capacity() const { return capacity_; }
  /// Waits until no ticket is out or the timeout passes; true when none is out.
  bool wait_idle(std::chrono::milliseconds timeout);

 private:
  void release(const std::string& client);
  const std::size_t capacity_;
  const std::size_t per_client_;
  mutable std::mutex mutex_;
  std::condition_variable idle_;
  std::size_t admitted_ = 0;
  std::map<std::string, std::size_t> by_client_;
};

}  // namespace grasp::server
