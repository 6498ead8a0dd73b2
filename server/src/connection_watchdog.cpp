#include "connection_watchdog.h"

#include <sys/socket.h>

#include <utility>
#include <vector>

namespace grasp::server::detail {

void ConnectionWatchdog::start(Limits limits, OnCut on_cut) {
  stop();
  const std::lock_guard<std::mutex> lock(mutex_);
  limits_ = limits;
  on_cut_ = std::move(on_cut);
  stopping_ = false;
  thread_ = std::thread([this] { run(); });
}

void ConnectionWatchdog::stop() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ConnectionWatchdog::opened(const ServedConnection& c) {
  const std::lock_guard<std::mutex> lock(mutex_);
  State& s = states_[&c];
  s.fd = c.stream.socket();
  s.peer = c.stream.remote_addr() + ":" + std::to_string(c.stream.remote_port());
  s.phase = Phase::kHeaders;
  s.since = std::chrono::steady_clock::now();
}

void ConnectionWatchdog::closed(const ServedConnection& c) {
  const std::lock_guard<std::mutex> lock(mutex_);
  states_.erase(&c);
}

void ConnectionWatchdog::set(const ServedConnection& c, Phase phase) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = states_.find(&c);
  if (it == states_.end()) return;  // not one FairServer reported
  it->second.phase = phase;
  it->second.since = std::chrono::steady_clock::now();
}

void ConnectionWatchdog::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!cv_.wait_for(lock, limits_.tick, [this] { return stopping_; })) {
    lock.unlock();
    check();
    lock.lock();
  }
}

void ConnectionWatchdog::check() {
  const auto now = std::chrono::steady_clock::now();
  std::vector<std::pair<std::string, const char*>> cut;  // peer, phase
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [connection, s] : states_) {
      const char* reason = nullptr;
      if (s.phase == Phase::kHeaders && now - s.since > limits_.headers) {
        reason = "headers";
      } else if (s.phase == Phase::kBody && now - s.since > limits_.body) {
        reason = "body";
      }
      if (reason == nullptr) continue;
      // Under the lock closed() takes: the descriptor is still this connection's.
      shutdown(s.fd, SHUT_RDWR);
      s.phase = Phase::kHandling;  // cut once
      cut.emplace_back(s.peer, reason);
    }
  }
  if (!on_cut_) return;
  for (const auto& [peer, phase] : cut) on_cut_(peer, phase);
}

}  // namespace grasp::server::detail
