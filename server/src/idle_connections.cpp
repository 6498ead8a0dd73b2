#include "idle_connections.h"

#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <vector>

namespace grasp::server::detail {
namespace {

/// How often the lot looks for connections past their idle deadline.
constexpr int kExpiryTickMs = 100;

}  // namespace

IdleConnections::IdleConnections(std::function<void(Ptr)> on_ready,
                                 std::function<void(Ptr)> on_expired)
    : on_ready_(std::move(on_ready)), on_expired_(std::move(on_expired)) {}

void IdleConnections::start() {
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  epoll_event e{};
  e.events = EPOLLIN;
  e.data.fd = wake_fd_;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &e);
  thread_ = std::thread([this] { run(); });
}

void IdleConnections::stop() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) return;
    stopped_ = true;
  }
  if (wake_fd_ >= 0) {
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = write(wake_fd_, &one, sizeof one);
  }
  if (thread_.joinable()) thread_.join();
  std::unordered_map<int, Entry> left;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    left.swap(parked_);
  }
  for (auto& [fd, entry] : left) on_expired_(std::move(entry.connection));
  if (epoll_fd_ >= 0) close(epoll_fd_);
  if (wake_fd_ >= 0) close(wake_fd_);
  epoll_fd_ = wake_fd_ = -1;
}

void IdleConnections::park(Ptr c, Clock::time_point deadline) {
  const int fd = c->stream.socket();
  std::unique_lock<std::mutex> lock(mutex_);
  if (stopped_ || epoll_fd_ < 0) {
    lock.unlock();
    on_expired_(std::move(c));
    return;
  }
  parked_[fd] = Entry{std::move(c), deadline};
  epoll_event e{};
  e.events = EPOLLIN | EPOLLRDHUP | EPOLLONESHOT;
  e.data.fd = fd;
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &e) != 0) {
    Ptr back = std::move(parked_[fd].connection);
    parked_.erase(fd);
    lock.unlock();
    on_ready_(std::move(back));  // served on a thread as before: it reads or times out there
  }
}

std::size_t IdleConnections::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return parked_.size();
}

void IdleConnections::run() {
  std::vector<epoll_event> events(256);
  auto next_expiry = Clock::now() + std::chrono::milliseconds(kExpiryTickMs);
  for (;;) {
    const int n =
        epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), kExpiryTickMs);
    if (n < 0 && errno != EINTR) break;
    std::vector<Ptr> ready;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (stopped_) return;
      for (int k = 0; k < n; ++k) {
        const int fd = events[k].data.fd;
        if (fd == wake_fd_) continue;
        const auto it = parked_.find(fd);
        if (it == parked_.end()) continue;
        epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
        ready.push_back(std::move(it->second.connection));
        parked_.erase(it);
      }
    }
    for (Ptr& c : ready) on_ready_(std::move(c));
    const auto now = Clock::now();
    if (now >= next_expiry) {
      expire(now);
      next_expiry = now + std::chrono::milliseconds(kExpiryTickMs);
    }
  }
}

void IdleConnections::expire(Clock::time_point now) {
  std::vector<Ptr> expired;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = parked_.begin(); it != parked_.end();) {
      if (it->second.deadline > now) {
        ++it;
        continue;
      }
      epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, it->first, nullptr);
      expired.push_back(std::move(it->second.connection));
      it = parked_.erase(it);
    }
  }
  for (Ptr& c : expired) on_expired_(std::move(c));
}

}  // namespace grasp::server::detail
