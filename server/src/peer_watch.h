#pragma once
// Whether the client of a request is still there. cpp-httplib 0.11.4 hands a handler no way to
// see that its connection went away, so an abandoned sweep would run to its deadline. PeerWatch
// finds the connection's socket among the process's descriptors (by the request's remote
// address and port and the local port) and peeks at it: EOF or an error means the client closed
// or reset the connection. Waiters counts the requests that wait on one single-flight sweep, so
// a sweep is cancelled only when none of them has a client left to answer.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

namespace grasp::server::detail {

/// A TCP socket of this process's network namespace that has a descriptor (inode != 0).
struct TcpSocket {
  std::string local_host, remote_host;  ///< numeric, as getnameinfo(NI_NUMERICHOST) writes them
  int local_port = -1, remote_port = -1;
  unsigned long inode = 0;
};

/// The TCP sockets of the namespace that have a descriptor, from the kernel's sock_diag netlink
/// interface: the kernel skips sockets in TIME_WAIT, SYN_RECV, LISTEN and CLOSE without writing
/// them out, and those not on local_port when it is > 0. nullopt when netlink is refused.
/// Neither lister calls anything on a descriptor another thread may be closing.
std::optional<std::vector<TcpSocket>> tcp_sockets_netlink(int local_port);
/// The same from /proc/self/net/tcp{,6}, every socket of the namespace. The kernel formats a
/// line for each, TIME_WAIT ones too: 13.6 ms with 8 200 of those on the 2-core test VM.
std::vector<TcpSocket> tcp_sockets_proc();
/// tcp_sockets_netlink, or tcp_sockets_proc where netlink is refused.
std::vector<TcpSocket> tcp_sockets(int local_port);

class PeerWatch {
 public:
  /// The socket connected to remote_addr:remote_port (as cpp-httplib formats them) on
  /// local_port (-1: any); null when no descriptor of this process matches. One scan of
  /// /proc/self/fd: call it once per sweep, not per check.
  static std::shared_ptr<PeerWatch> find(const std::string& remote_addr, int remote_port,
                                         int local_port);

  /// True once the peer has closed or reset the connection. Cheap and thread-safe: at most one
  /// poll + recv(MSG_PEEK) per `interval`, the last answer otherwise; once true, stays true.
  /// Only valid while the request's handler runs (cpp-httplib closes the socket after it).
  /// A client that half-closes (shutdown(SHUT_WR)) and still waits for its answer counts as gone.
  bool gone() const;

  explicit PeerWatch(int fd, std::chrono::milliseconds interval = std::chrono::milliseconds(20))
      : fd_(fd), interval_ns_(std::chrono::nanoseconds(interval).count()) {}
  int fd() const { return fd_; }

 private:
  const int fd_;
  const long long interval_ns_;
  mutable std::atomic<long long> next_check_ns_{0};
  mutable std::atomic<bool> gone_{false};
};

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

/// Cuts connections that take too long to send a request. cpp-httplib 0.11.4 times out each read
/// (5 s) but not a whole request, so a client dribbling a header byte every few seconds
/// (slowloris) would hold an HTTP thread for ever, and nothing bounds the number of header lines.
/// A thread scans the process's sockets on the listening port every `tick` and shuts down
/// (SHUT_RDWR) a connection that has waited for its request's headers longer than `headers` or
/// has been reading its body longer than `body`. The scan lists sockets with tcp_sockets() and
/// calls nothing on the connections' descriptors (the connection threads close them at any time; a
/// cut finds the socket by its inode at that moment).
/// The connection threads report the phases: body_phase() once the headers are parsed,
/// handling() when the handler runs (no deadline: the sweep has its own), answered() after the
/// answer (the next request's headers are then awaited). A connection first seen by a scan is
/// awaiting headers since then, also while it waits for an HTTP thread.
class ConnectionWatchdog {
 public:
  struct Limits {
    std::chrono::milliseconds headers{10000};
    std::chrono::milliseconds body{60000};
    std::chrono::milliseconds tick{1000};
  };
  /// Called on the watchdog's thread for each connection cut: peer "addr:port", phase
  /// ("headers" or "body").
  using OnCut = std::function<void(const std::string& peer, const char* phase)>;

  ConnectionWatchdog() = default;
  ~ConnectionWatchdog() { stop(); }
  ConnectionWatchdog(const ConnectionWatchdog&) = delete;
  ConnectionWatchdog& operator=(const ConnectionWatchdog&) = delete;

  /// Starts the scans of connections on local_port (the listening port).
  void start(int local_port, Limits limits, OnCut on_cut);
  void stop();

  void body_phase(const std::string& addr, int port) { set(addr, port, Phase::kBody); }
  void handling(const std::string& addr, int port) { set(addr, port, Phase::kHandling); }
  void answered(const std::string& addr, int port) { set(addr, port, Phase::kHeaders); }

 private:
  enum class Phase { kHeaders, kBody, kHandling };
  struct State {
    Phase phase = Phase::kHeaders;
    std::chrono::steady_clock::time_point since;
    bool live = false;  ///< seen by the current scan
  };
  void set(const std::string& addr, int port, Phase phase);
  void run();
  void scan();

  Limits limits_;
  OnCut on_cut_;
  int local_port_ = -1;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::unordered_map<std::string, State> states_;  ///< by peer "addr:port"
  std::thread thread_;
};

}  // namespace grasp::server::detail
