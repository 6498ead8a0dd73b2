#pragma once
// A bounded task queue for cpp-httplib's connections (0.11.4's default ThreadPool queues them
// without bound): a fixed set of threads; when `capacity` connections already wait, enqueue()
// blocks the accept loop, so further clients wait in the kernel's listen backlog instead of
// in our memory.

#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace grasp::server::detail {

class BoundedTaskQueue : public httplib::TaskQueue {
 public:
  /// queued: updated with the number of waiting connections (read by /metrics and /readyz).
  BoundedTaskQueue(std::size_t threads, std::size_t capacity, std::atomic<std::size_t>& queued)
      : capacity_(capacity), queued_(queued) {
    for (std::size_t k = 0; k < threads; ++k) threads_.emplace_back([this] { work(); });
  }
  ~BoundedTaskQueue() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [this] { return stopping_ || jobs_.size() < capacity_; });
    jobs_.push_back(std::move(fn));
    queued_.store(jobs_.size());
    lock.unlock();
    not_empty_.notify_one();
  }

  /// Runs what is queued, then joins the threads.
  void shutdown() override {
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

 private:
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
      }
      not_full_.notify_one();
      fn();
    }
  }

  const std::size_t capacity_;
  std::atomic<std::size_t>& queued_;
  std::vector<std::thread> threads_;
  std::deque<std::function<void()>> jobs_;
  std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  bool stopping_ = false;
};

}  // namespace grasp::server::detail
