#pragma once
// Keep-alive connections waiting for their next request without an HTTP thread: one epoll set
// and one thread. A parked connection goes back to the HTTP queue (on_ready) as soon as bytes
// arrive on it, or is closed once its idle deadline passes (on_expired). The lot owns what is
// parked; stop() closes everything still in it, and a park() after stop() closes at once.

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "served_connection.h"

namespace grasp::server::detail {

class IdleConnections {
 public:
  using Clock = std::chrono::steady_clock;
  using Ptr = std::unique_ptr<ServedConnection>;
  /// on_ready / on_expired run on the lot's thread (on_expired also in stop()).
  IdleConnections(std::function<void(Ptr)> on_ready, std::function<void(Ptr)> on_expired);
  ~IdleConnections() { stop(); }
  IdleConnections(const IdleConnections&) = delete;
  IdleConnections& operator=(const IdleConnections&) = delete;

  void start();
  /// Closes every parked connection (through on_expired) and joins the thread.
  void stop();
  /// Parks c until bytes arrive or `deadline`; closes it (on_expired) after stop().
  void park(Ptr c, Clock::time_point deadline);
  std::size_t size() const;

 private:
  struct Entry {
    Ptr connection;
    Clock::time_point deadline;
  };
  void run();
  void expire(Clock::time_point now);

  std::function<void(Ptr)> on_ready_, on_expired_;
  int epoll_fd_ = -1;
  int wake_fd_ = -1;  ///< an eventfd in the set: stop() makes it readable
  mutable std::mutex mutex_;
  bool stopped_ = false;
  std::unordered_map<int, Entry> parked_;  ///< by socket
  std::thread thread_;
};

}  // namespace grasp::server::detail
