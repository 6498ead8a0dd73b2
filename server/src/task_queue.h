#pragma once
// The HTTP threads and their queue of connections (0.11.4's default ThreadPool queues them
// without bound): a fixed set of threads, one FIFO for new connections and for connections
// coming back with their next request. When `capacity` jobs already wait, enqueue() (the accept
// loop's) blocks, so further clients wait in the kernel's listen backlog instead of in our
// memory; resume() (a parked connection whose next request arrived) never blocks.
//
// The pool is short of threads while busy + queued >= high_water; it is no longer short once
// that falls to high_water / 2 (hysteresis, so the flag does not flip on every job). While it is
// short, pressure_fd() is readable: a thread waiting on a keep-alive connection polls it beside
// the socket and gives the thread back at once (fair_server.h).

#include <httplib.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace grasp::server::detail {

class BoundedTaskQueue : public httplib::TaskQueue {
 public:
  /// queued, busy: kept up to date with the waiting jobs and the threads running one (read by
  /// /metrics and /readyz); open: incremented for each new connection (enqueue()).
  BoundedTaskQueue(std::size_t threads, std::size_t capacity, std::size_t high_water,
                   std::atomic<std::size_t>& queued, std::atomic<std::size_t>& busy,
                   std::atomic<std::size_t>& open)
      : capacity_(capacity),
        high_water_(std::max<std::size_t>(high_water, 1)),
        queued_(queued),
        busy_(busy),
        open_(open),
        pressure_fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
    for (std::size_t k = 0; k < threads; ++k) threads_.emplace_back([this] { work(); });
  }
  ~BoundedTaskQueue() override {
    shutdown();
    if (pressure_fd_ >= 0) close(pressure_fd_);
  }

  /// A new connection (cpp-httplib's accept loop): waits while `capacity` jobs wait.
  void enqueue(std::function<void()> fn) override {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [this] { return stopping_ || jobs_.size() < capacity_; });
    open_.fetch_add(1, std::memory_order_relaxed);
    push_locked(std::move(fn));
    lock.unlock();
    not_empty_.notify_one();
  }

  /// A connection coming back for its next request: at the back of the same queue, never waits.
  void resume(std::function<void()> fn) {
    std::unique_lock<std::mutex> lock(mutex_);
    push_locked(std::move(fn));
    lock.unlock();
    not_empty_.notify_one();
  }

  /// Called once when shutdown() begins, before it waits for the threads (FairServer stops its
  /// idle connections there, so nothing resumes into a queue that is going away).
  void set_before_shutdown(std::function<void()> f) { before_shutdown_ = std::move(f); }

  /// Runs what is queued, then joins the threads.
  void shutdown() override {
    if (auto f = std::exchange(before_shutdown_, nullptr)) f();
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_ && threads_.empty()) return;
      stopping_ = true;
    }
    not_empty_.notify_all();
    not_full_.notify_all();
    for (std::thread& t : threads_) t.join();
    threads_.clear();
  }

  /// From now on short for good: threads waiting on idle connections wake and close them.
  void close_idle() {
    const std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
    if (!short_.exchange(true) && pressure_fd_ >= 0) {
      const std::uint64_t v = 1;
      [[maybe_unused]] const ssize_t n = ::write(pressure_fd_, &v, sizeof v);
    }
  }

  bool short_of_threads() const { return short_.load(std::memory_order_relaxed); }
  /// Readable while short_of_threads() (an eventfd; -1 if none could be made).
  int pressure_fd() const { return pressure_fd_; }
  /// Jobs waiting for a thread.
  std::size_t waiting() const { return queued_.load(std::memory_order_relaxed); }

 private:
  void push_locked(std::function<void()> fn) {
    jobs_.push_back(std::move(fn));
    queued_.store(jobs_.size());
    update_pressure_locked();
  }

  void update_pressure_locked() {
    if (closing_) return;
    const std::size_t load = busy_count_ + jobs_.size();
    const bool was = short_.load(std::memory_order_relaxed);
    const bool now = was ? load > high_water_ / 2 : load >= high_water_;
    if (now == was) return;
    short_.store(now, std::memory_order_relaxed);
    if (pressure_fd_ < 0) return;
    std::uint64_t v = 1;
    // Set: the count becomes 1 (readable); clear: read it back to 0. Under mutex_, in order.
    [[maybe_unused]] const ssize_t n =
        now ? ::write(pressure_fd_, &v, sizeof v) : ::read(pressure_fd_, &v, sizeof v);
  }

  void work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        not_empty_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
        if (jobs_.empty()) return;
        fn = std::move(jobs_.front());
        jobs_.pop_front();
        queued_.store(jobs_.size());
        ++busy_count_;
        busy_.store(busy_count_);
      }
      not_full_.notify_one();
      fn();
      fn = nullptr;
      const std::lock_guard<std::mutex> lock(mutex_);
      --busy_count_;
      busy_.store(busy_count_);
      update_pressure_locked();
    }
  }

  const std::size_t capacity_;
  const std::size_t high_water_;
  std::atomic<std::size_t>& queued_;
  std::atomic<std::size_t>& busy_;
  std::atomic<std::size_t>& open_;
  const int pressure_fd_;
  std::atomic<bool> short_{false};
  std::function<void()> before_shutdown_;
  std::vector<std::thread> threads_;
  std::deque<std::function<void()>> jobs_;
  std::size_t busy_count_ = 0;  ///< guarded by mutex_
  std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  bool stopping_ = false;
  bool closing_ = false;  ///< close_idle() was called
};

}  // namespace grasp::server::detail
