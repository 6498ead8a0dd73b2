#include "peer_watch.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace grasp::server::detail {
namespace {

/// A TCP socket of this process's network namespace, from /proc/self/net/tcp{,6}.
struct TcpSocket {
  std::string local_host, remote_host;  ///< numeric, as getnameinfo(NI_NUMERICHOST) writes them
  int local_port = -1, remote_port = -1;
  unsigned long inode = 0;
};

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

/// "0100007F:1F90" (IPv4) or 32 hex digits ":" port (IPv6), as the kernel prints them: the
/// address in host-order 32-bit words, the port in plain hex.
bool parse_endpoint(const std::string& text, bool v6, std::string& host, int& port) {
  const std::size_t colon = text.find(':');
  const std::size_t digits = v6 ? 32 : 8;
  if (colon != digits || text.size() <= colon + 1) return false;
  unsigned char bytes[16] = {};
  for (std::size_t w = 0; w < digits / 8; ++w) {
    std::uint32_t word = 0;
    for (std::size_t k = 0; k < 8; ++k) {
      const int d = hex_digit(text[w * 8 + k]);
      if (d < 0) return false;
      word = (word << 4) | static_cast<std::uint32_t>(d);
    }
    std::memcpy(bytes + 4 * w, &word, 4);  // host order, as the kernel wrote it
  }
  char buf[INET6_ADDRSTRLEN] = {};
  if (inet_ntop(v6 ? AF_INET6 : AF_INET, bytes, buf, sizeof buf) == nullptr) return false;
  host = buf;
  char* end = nullptr;
  port = static_cast<int>(std::strtol(text.c_str() + colon + 1, &end, 16));
  return end != nullptr && *end == '\0';
}

/// Every TCP socket of the process's namespace with its inode. Reads /proc files only: no call
/// on a descriptor another thread may be closing.
std::vector<TcpSocket> tcp_sockets() {
  std::vector<TcpSocket> out;
  for (const bool v6 : {false, true}) {
    std::ifstream in(v6 ? "/proc/self/net/tcp6" : "/proc/self/net/tcp");
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout;
      unsigned long inode = 0;
      if (!(fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >>
            timeout >> inode)) {
        continue;
      }
      TcpSocket s;
      s.inode = inode;
      if (inode != 0 && parse_endpoint(local, v6, s.local_host, s.local_port) &&
          parse_endpoint(remote, v6, s.remote_host, s.remote_port)) {
        out.push_back(std::move(s));
      }
    }
  }
  return out;
}

/// The descriptor of this process whose link reads socket:[inode], or -1. readlink on
/// /proc/self/fd/N: a path, not a call on the descriptor.
int fd_of_inode(unsigned long inode) {
  const std::string want = "socket:[" + std::to_string(inode) + "]";
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) return -1;
  int found = -1;
  while (const dirent* e = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0') continue;
    char link[64] = {};
    const std::string path = std::string("/proc/self/fd/") + e->d_name;
    const ssize_t n = readlink(path.c_str(), link, sizeof link - 1);
    if (n > 0 && want.compare(0, std::string::npos, link, static_cast<std::size_t>(n)) == 0) {
      found = static_cast<int>(fd);
      break;
    }
  }
  closedir(dir);
  return found;
}

/// A connection accepted on local_port: its remote address, "" for listening sockets.
bool accepted_on(const TcpSocket& s, int local_port) {
  return s.local_port == local_port && s.remote_port > 0;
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
  for (const TcpSocket& s : tcp_sockets()) {
    if (s.remote_port != remote_port || s.remote_host != remote_addr) continue;
    if (local_port >= 0 && s.local_port != local_port) continue;
    const int fd = fd_of_inode(s.inode);
    if (fd >= 0) return std::make_shared<PeerWatch>(fd);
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
  // The connections on the listening port, from /proc/self/net/tcp{,6}: the scan calls nothing
  // on descriptors, which the connection threads close and the kernel reuses at any time.
  std::vector<std::pair<unsigned long, std::string>> connections;  // inode, "addr:port"
  for (const TcpSocket& s : tcp_sockets()) {
    if (accepted_on(s, local_port_)) {
      connections.emplace_back(s.inode, s.remote_host + ":" + std::to_string(s.remote_port));
    }
  }
  std::vector<std::pair<unsigned long, std::string>> cut;
  std::vector<const char*> why;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [key, s] : states_) s.live = false;
    for (const auto& [inode, key] : connections) {
      auto [it, fresh] = states_.try_emplace(key);
      State& s = it->second;
      if (fresh) s.since = now;
      s.live = true;
      const char* reason = nullptr;
      if (s.phase == Phase::kHeaders && now - s.since > limits_.headers) {
        reason = "headers";
      } else if (s.phase == Phase::kBody && now - s.since > limits_.body) {
        reason = "body";
      }
      if (reason != nullptr) {
        cut.emplace_back(inode, key);
        why.push_back(reason);
        s.phase = Phase::kHandling;  // cut once
      }
    }
    for (auto it = states_.begin(); it != states_.end();) {
      it = it->second.live ? std::next(it) : states_.erase(it);
    }
  }
  for (std::size_t k = 0; k < cut.size(); ++k) {
    // The socket by its inode: a descriptor closed and reused since the scan has another one.
    const int fd = fd_of_inode(cut[k].first);
    if (fd < 0) continue;
    shutdown(fd, SHUT_RDWR);
    if (on_cut_) on_cut_(cut[k].second, why[k]);
  }
}

}  // namespace grasp::server::detail
