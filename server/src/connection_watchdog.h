#pragma once
// The connection watchdog: cuts connections that send their request too slowly.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>

#include "served_connection.h"

namespace grasp::server::detail {

/// Cuts connections that take too long to send a request. cpp-httplib 0.11.4 times out each read
/// (5 s) but not a whole request, so a client dribbling a header byte every few seconds
/// (slowloris) would hold an HTTP thread for ever, and nothing bounds the number of header lines.
/// FairServer, which owns every connection, reports each one from the moment an HTTP thread takes
/// it (opened) until just before its descriptor closes (closed); the connection threads report
/// the phases: body_phase() once the headers are parsed, handling() when the handler runs (no
/// deadline: the sweep has its own), answered() after the answer (the next request's headers are
/// then awaited, also while the connection is parked without a thread). A thread checks the
/// connections every `tick` and shuts down (SHUT_RDWR) one that has waited for its request's
/// headers longer than `headers` or has been reading its body longer than `body`. The shutdown
/// happens under the same lock as closed(), so it never reaches a descriptor that was closed and
/// reused.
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

  /// Starts the checks; connections reported before are checked too.
  void start(Limits limits, OnCut on_cut);
  void stop();

  /// c is served from now, awaiting its first request's headers.
  void opened(const ServedConnection& c);
  /// c's descriptor is about to close: it is forgotten, never cut after this returns.
  void closed(const ServedConnection& c);
  void body_phase(const ServedConnection& c) { set(c, Phase::kBody); }
  void handling(const ServedConnection& c) { set(c, Phase::kHandling); }
  void answered(const ServedConnection& c) { set(c, Phase::kHeaders); }

 private:
  enum class Phase { kHeaders, kBody, kHandling };
  struct State {
    int fd = -1;
    std::string peer;  ///< "addr:port", for the report
    Phase phase = Phase::kHeaders;
    std::chrono::steady_clock::time_point since;
  };
  void set(const ServedConnection& c, Phase phase);
  void run();
  void check();

  Limits limits_;
  OnCut on_cut_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::unordered_map<const ServedConnection*, State> states_;
  std::thread thread_;
};

}  // namespace grasp::server::detail
