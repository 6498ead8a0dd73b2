#include "grasp/server/worker_pool.h"

#include <algorithm>
#include <exception>

namespace grasp::server {

/// One parallel_for: shared by its runner tasks, which may start after the call has returned
/// (they then find no index left and touch nothing but this state).
struct WorkerPool::Batch {
  std::size_t n = 0;
  const std::function<void(std::size_t)>* body = nullptr;  ///< valid while done < n
  std::atomic<std::size_t> next{0};
  std::atomic<bool> started{false};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::condition_variable cv;
  std::size_t done = 0;  ///< indices finished or skipped; guarded by mutex
  std::exception_ptr error;
};

WorkerPool::WorkerPool(unsigned threads) {
  const unsigned n = std::max(1u, threads);
  threads_.reserve(n);
  for (unsigned k = 0; k < n; ++k) threads_.emplace_back([this] { work(); });
}

WorkerPool::~WorkerPool() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::enqueue(std::function<void()> task) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    tasks_.push_back(std::move(task));
  }
  cv_.notify_one();
}

void WorkerPool::work() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return stopping_ || !tasks_.empty(); });
      if (tasks_.empty()) return;  // stopping, and nothing left
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    task();
  }
}

void WorkerPool::parallel_for(std::size_t n, const std::function<void(std::size_t)>& body) {
  if (n == 0) return;
  auto batch = std::make_shared<Batch>();
  batch->n = n;
  batch->body = &body;
  const auto runner = [this, batch] {
    if (!batch->started.exchange(true)) running_batches_.fetch_add(1);
    for (std::size_t k = batch->next.fetch_add(1); k < batch->n; k = batch->next.fetch_add(1)) {
      if (!batch->failed.load()) {
        try {
          (*batch->body)(k);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(batch->mutex);
          if (!batch->error) batch->error = std::current_exception();
          batch->failed.store(true);
        }
      }
      bool last = false;
      {
        const std::lock_guard<std::mutex> lock(batch->mutex);
        last = ++batch->done == batch->n;
      }
      if (last) {
        running_batches_.fetch_sub(1);
        batch->cv.notify_all();
      }
    }
  };
  const std::size_t runners = std::min<std::size_t>(n, threads_.size());
  for (std::size_t r = 0; r < runners; ++r) enqueue(runner);
  std::unique_lock<std::mutex> lock(batch->mutex);
  batch->cv.wait(lock, [&] { return batch->done == batch->n; });
  if (batch->error) std::rethrow_exception(batch->error);
}

Executor WorkerPool::executor() {
  return [this](std::size_t n, const std::function<void(std::size_t)>& body) {
    parallel_for(n, body);
  };
}

// ------------------------------------------------------------------ Admission

Admission::Admission(std::size_t capacity, std::size_t per_client)
    : capacity_(capacity), per_client_(per_client) {}

Admission::Ticket Admission::try_admit(const std::string& client) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (admitted_ >= capacity_) return Ticket(Refusal::kFull);
  std::size_t& mine = by_client_[client];
  if (per_client_ != 0 && mine >= per_client_) {
    if (mine == 0) by_client_.erase(client);
    return Ticket(Refusal::kClientLimit);
  }
  ++mine;
  ++admitted_;
  return Ticket(this, client);
}

void Admission::release(const std::string& client) {
  bool idle = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = by_client_.find(client);
    if (it != by_client_.end() && --it->second == 0) by_client_.erase(it);
    idle = --admitted_ == 0;
  }
  if (idle) idle_.notify_all();
}

std::size_t Admission::admitted() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return admitted_;
}

bool Admission::wait_idle(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return idle_.wait_for(lock, timeout, [this] { return admitted_ == 0; });
}

Admission::Ticket::Ticket(Ticket&& other) noexcept
    : owner_(other.owner_), client_(std::move(other.client_)), refusal_(other.refusal_) {
  other.owner_ = nullptr;
}

Admission::Ticket& Admission::Ticket::operator=(Ticket&& other) noexcept {
  if (this != &other) {
    release();
    owner_ = other.owner_;
    client_ = std::move(other.client_);
    refusal_ = other.refusal_;
    other.owner_ = nullptr;
  }
  return *this;
}

Admission::Ticket::~Ticket() {
  release();
}

void Admission::Ticket::release() {
  if (owner_) owner_->release(client_);
  owner_ = nullptr;
}

}  // namespace grasp::server
