#pragma once
// cpp-httplib's Server with a connection loop of graspd's own, so that no client or group of
// clients can hold the HTTP threads. cpp-httplib 0.11.4 keeps a thread on a keep-alive
// connection for as long as the client sends within the keep-alive timeout, and listens with a
// backlog of 5. Here (docs/operations.md, "Connection fairness"):
//
// - A connection keeps its thread between requests only while the pool is not short of threads
//   (every thread busy and a connection waiting; task_queue.h). When it is short, a connection
//   waiting for its next request is parked (idle_connections.h): no thread until its bytes
//   arrive, then back into the one FIFO queue. A thread already waiting on an idle connection
//   wakes as soon as the pool turns short.
// - While connections wait for a thread, a connection goes to the back of the queue after each
//   answer: requests are served in turn, whatever connection they come on.
// - At most `client_connections` open connections per client address (0: no limit); one past it
//   gets a 429 problem (Impl::pre_route) and is closed, without holding a thread while it idles.
// - The listen backlog is raised from 5 to 4096 (the kernel caps it at net.core.somaxconn):
//   a burst of connections waits in the kernel's queue in order instead of having its SYNs
//   dropped and retried 1, 3, 7 s later.

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "connection_watchdog.h"
#include "idle_connections.h"
#include "served_connection.h"
#include "task_queue.h"

namespace grasp::server::detail {

class FairServer : public httplib::Server {
 public:
  struct Options {
    std::size_t threads = 64;
    std::size_t queue_capacity = 256;            ///< new connections waiting before accept pauses
    std::size_t client_connections = 0;          ///< per client address; 0: no limit
    std::chrono::milliseconds keep_alive{2000};  ///< idle time before a connection is closed
    std::size_t keep_alive_max = 1000;           ///< requests on one connection
    std::chrono::milliseconds read_timeout{5000}, write_timeout{5000};
  };
  /// Counts for /metrics.
  struct Stats {
    std::size_t open = 0;                  ///< accepted, not yet closed
    std::size_t idle = 0;                  ///< parked: waiting for a request without a thread
    std::size_t busy = 0;                  ///< HTTP threads serving a connection
    std::size_t queued = 0;                ///< connections waiting for a thread
    std::uint64_t parked_total = 0;        ///< times a connection gave its thread back
    std::uint64_t client_limit_total = 0;  ///< connections closed past --client-connections
  };

  explicit FairServer(Options options);
  ~FairServer() override;

  /// cpp-httplib's listen_after_bind with the larger backlog and the idle-connection lot.
  bool serve();
  /// Before stop(): closes parked connections; waiting ones close instead of waiting on.
  void stop_idle();
  Stats stats() const;
  /// Watches every connection this server serves (start it with the limits; connection_watchdog.h).
  ConnectionWatchdog& watchdog() { return watchdog_; }
  std::size_t queued() const { return queued_.load(std::memory_order_relaxed); }

 private:
  using Ptr = std::unique_ptr<ServedConnection>;
  bool process_and_close_socket(socket_t sock) override;
  /// Serves requests on c until it is closed, parked or sent to the back of the queue.
  void run(Ptr c);
  /// True when a request is there to read; false when c is to be parked or closed (*expired).
  bool wait_for_request(ServedConnection& c, bool* expired) const;
  void park(Ptr c);
  void finish(Ptr c);  ///< closes c, releasing its address's count
  bool admit(ServedConnection& c);

  const Options options_;
  ConnectionWatchdog watchdog_;  ///< before every member that holds connections: outlives them
  std::atomic<std::size_t> queued_{0}, busy_{0};
  std::atomic<std::size_t> open_{0};
  std::atomic<std::uint64_t> parked_total_{0}, client_limit_total_{0};
  std::atomic<bool> stopping_{false};
  /// Set by new_task_queue, for resume(); null again once the queue shuts down.
  std::atomic<BoundedTaskQueue*> queue_{nullptr};
  std::mutex queue_mutex_;  ///< between close_idle() on the queue and its shutdown
  IdleConnections idle_;
  mutable std::mutex clients_mutex_;
  std::map<std::string, std::size_t> clients_;  ///< open connections per address
};

}  // namespace grasp::server::detail
