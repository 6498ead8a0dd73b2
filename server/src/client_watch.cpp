#include "client_watch.h"

#include <poll.h>
#include <sys/socket.h>

#include <cerrno>

namespace grasp::server::detail {
namespace {

long long now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

bool ClientWatch::client_closed() const {
  if (closed_.load(std::memory_order_relaxed)) return true;
  const long long now = now_ns();
  long long due = next_check_ns_.load(std::memory_order_relaxed);
  // One caller per interval does the check; the others take the last answer.
  if (now < due || !next_check_ns_.compare_exchange_strong(due, now + interval_ns_)) return false;
  pollfd p{fd_, POLLIN | POLLRDHUP, 0};
  if (poll(&p, 1, 0) <= 0) return false;
  bool closed = (p.revents & (POLLERR | POLLHUP | POLLNVAL | POLLRDHUP)) != 0;
  if (!closed && (p.revents & POLLIN) != 0) {
    char byte = 0;
    const ssize_t n = recv(fd_, &byte, 1, MSG_PEEK | MSG_DONTWAIT);
    closed = n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR);
  }
  if (closed) closed_.store(true, std::memory_order_relaxed);
  return closed;
}

}  // namespace grasp::server::detail
