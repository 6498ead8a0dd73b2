#include "peer_watch.h"

#include <dirent.h>
#include <linux/tcp.h>  // struct tcp_info with tcpi_bytes_received (glibc's lacks it)
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <vector>

namespace grasp::server::detail {
namespace {

/// Numeric host and port of an address, as cpp-httplib's get_remote_ip_and_port gives them.
bool host_port(const sockaddr_storage& addr, socklen_t len, std::string& host, int& port) {
  char buf[NI_MAXHOST];
  if (getnameinfo(reinterpret_cast<const sockaddr*>(&addr), len, buf, sizeof buf, nullptr, 0,
                  NI_NUMERICHOST) != 0) {
    return false;
  }
  host = buf;
  if (addr.ss_family == AF_INET) {
    port = ntohs(reinterpret_cast<const sockaddr_in&>(addr).sin_port);
  } else if (addr.ss_family == AF_INET6) {
    port = ntohs(reinterpret_cast<const sockaddr_in6&>(addr).sin6_port);
  } else {
    return false;
  }
  return true;
}

bool matches(int fd, const std::string& remote_addr, int remote_port, int local_port) {
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISSOCK(st.st_mode)) return false;
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  std::string host;
  int port = -1;
  if (getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return false;
  if (!host_port(addr, len, host, port) || port != remote_port || host != remote_addr) return false;
  if (local_port < 0) return true;
  len = sizeof addr;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return false;
  return host_port(addr, len, host, port) && port == local_port;
}

/// The socket descriptors of this process (one scan of /proc/self/fd).
std::vector<int> socket_fds() {
  std::vector<int> out;
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) return out;
  const int own = dirfd(dir);
  while (const dirent* e = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == own) continue;
    struct stat st {};
    if (fstat(static_cast<int>(fd), &st) == 0 && S_ISSOCK(st.st_mode)) {
      out.push_back(static_cast<int>(fd));
    }
  }
  closedir(dir);
  return out;
}

/// "addr:port" of fd's peer when fd is a connection on local_port; "" otherwise.
std::string connection_key(int fd, int local_port) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  std::string host;
  int port = -1;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0 ||
      !host_port(addr, len, host, port) || port != local_port) {
    return {};
  }
  len = sizeof addr;
  if (getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0 ||
      !host_port(addr, len, host, port)) {
    return {};
  }
  return host + ":" + std::to_string(port);
}

std::uint64_t bytes_received(int fd) {
  tcp_info info{};
  socklen_t len = sizeof info;
  if (getsockopt(fd, IPPROTO_TCP, TCP_INFO, &info, &len) != 0) return 0;
  return info.tcpi_bytes_received;
}

long long now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::shared_ptr<PeerWatch> PeerWatch::find(const std::string& remote_addr, int remote_port,
                                           int local_port) {
  if (remote_addr.empty() || remote_port <= 0) return nullptr;
  for (const int fd : socket_fds()) {
    if (matches(fd, remote_addr, remote_port, local_port)) return std::make_shared<PeerWatch>(fd);
  }
  return nullptr;
}

bool PeerWatch::gone() const {
  if (gone_.load(std::memory_order_relaxed)) return true;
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
  if (closed) gone_.store(true, std::memory_order_relaxed);
  return closed;
}

std::unique_ptr<Waiters::Guard> Waiters::join(const std::string& key) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++count_[key];
  }
  return std::make_unique<Guard>(*this, key);
}

std::size_t Waiters::count(const std::string& key) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = count_.find(key);
  return it == count_.end() ? 0 : it->second;
}

void Waiters::leave(const std::string& key) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = count_.find(key);
  if (it != count_.end() && --it->second == 0) count_.erase(it);
}

// ------------------------------------------------------------------ ConnectionWatchdog

void ConnectionWatchdog::start(int local_port, Limits limits, OnCut on_cut) {
  stop();
  const std::lock_guard<std::mutex> lock(mutex_);
  local_port_ = local_port;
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

void ConnectionWatchdog::set(const std::string& addr, int port, Phase phase) {
  const std::lock_guard<std::mutex> lock(mutex_);
  State& s = states_[addr + ":" + std::to_string(port)];
  s.phase = phase;
  s.since = std::chrono::steady_clock::now();
  s.bytes_at_since = UINT64_MAX;
}

void ConnectionWatchdog::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!cv_.wait_for(lock, limits_.tick, [this] { return stopping_; })) {
    lock.unlock();
    scan();
    lock.lock();
  }
}

void ConnectionWatchdog::scan() {
  const auto now = std::chrono::steady_clock::now();
  const std::vector<int> fds = socket_fds();
  std::vector<std::pair<int, std::string>> connections;
  for (const int fd : fds) {
    std::string key = connection_key(fd, local_port_);
    if (!key.empty()) connections.emplace_back(fd, std::move(key));
  }
  std::vector<std::pair<int, std::string>> cut;
  std::vector<const char*> why;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [key, s] : states_) s.live = false;
    for (const auto& [fd, key] : connections) {
      auto [it, fresh] = states_.try_emplace(key);
      State& s = it->second;
      if (fresh) s.since = now;
      s.live = true;
      const char* reason = nullptr;
      if (s.phase == Phase::kHeaders) {
        const std::uint64_t bytes = bytes_received(fd);
        if (s.bytes_at_since == UINT64_MAX) s.bytes_at_since = bytes;
        if (now - s.since > limits_.headers) {
          reason = "headers";
        } else if (bytes - s.bytes_at_since > limits_.header_bytes) {
          reason = "header_bytes";
        }
      } else if (s.phase == Phase::kBody && now - s.since > limits_.body) {
        reason = "body";
      }
      if (reason != nullptr) {
        cut.emplace_back(fd, key);
        why.push_back(reason);
        s.phase = Phase::kHandling;  // cut once
      }
    }
    for (auto it = states_.begin(); it != states_.end();) {
      it = it->second.live ? std::next(it) : states_.erase(it);
    }
  }
  for (std::size_t k = 0; k < cut.size(); ++k) {
    // The descriptor may have been closed and reused since the scan: check its peer again.
    if (connection_key(cut[k].first, local_port_) != cut[k].second) continue;
    shutdown(cut[k].first, SHUT_RDWR);
    if (on_cut_) on_cut_(cut[k].second, why[k]);
  }
}

}  // namespace grasp::server::detail
