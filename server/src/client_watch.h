#pragma once
// Whether the client of a request is still there. cpp-httplib 0.11.4 hands a handler no way to
// see that its connection went away, so an abandoned sweep would run to its deadline. The
// handler's connection is FairServer's (this_connection(), served_connection.h); ClientWatch
// peeks at its socket: EOF or an error means the client closed or reset the connection.

#include <atomic>
#include <chrono>

namespace grasp::server::detail {

class ClientWatch {
 public:
  explicit ClientWatch(int fd, std::chrono::milliseconds interval = std::chrono::milliseconds(20))
      : fd_(fd), interval_ns_(std::chrono::nanoseconds(interval).count()) {}

  /// True once the client has closed or reset the connection. Cheap and thread-safe: at most
  /// one poll + recv(MSG_PEEK) per `interval`, the last answer otherwise; once true, stays true.
  /// Only valid while the request's handler runs (the connection closes after it). A client
  /// that half-closes (shutdown(SHUT_WR)) and still waits for its answer counts as gone.
  bool client_closed() const;
  int fd() const { return fd_; }

 private:
  const int fd_;
  const long long interval_ns_;
  mutable std::atomic<long long> next_check_ns_{0};
  mutable std::atomic<bool> closed_{false};
};

}  // namespace grasp::server::detail
