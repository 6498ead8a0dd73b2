#include "socket_stream.h"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace grasp::server::detail {
namespace {

/// The address as cpp-httplib formats it (getnameinfo, numeric host): "127.0.0.1", "::1".
void name_of(const sockaddr_storage& addr, socklen_t len, std::string& ip, int& port) {
  char host[NI_MAXHOST] = {};
  if (getnameinfo(reinterpret_cast<const sockaddr*>(&addr), len, host, sizeof host, nullptr, 0,
                  NI_NUMERICHOST) == 0) {
    ip = host;
  }
  if (addr.ss_family == AF_INET) {
    port = ntohs(reinterpret_cast<const sockaddr_in&>(addr).sin_port);
  } else if (addr.ss_family == AF_INET6) {
    port = ntohs(reinterpret_cast<const sockaddr_in6&>(addr).sin6_port);
  }
}

/// poll(2) for one event, retried on EINTR: > 0 ready, 0 timed out, < 0 error.
int wait_for(int fd, short events, int timeout_ms) {
  pollfd p{fd, events, 0};
  for (;;) {
    const int n = poll(&p, 1, timeout_ms);
    if (n < 0 && errno == EINTR) continue;
    return n;
  }
}

int to_ms(std::chrono::milliseconds d) {
  return static_cast<int>(std::clamp<long long>(d.count(), 0, 1 << 30));
}

}  // namespace

SocketStream::SocketStream(int fd, std::chrono::milliseconds read_timeout,
                           std::chrono::milliseconds write_timeout)
    : fd_(fd), read_timeout_ms_(to_ms(read_timeout)), write_timeout_ms_(to_ms(write_timeout)) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (getpeername(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    name_of(addr, len, remote_addr_, remote_port_);
  }
  len = sizeof addr;
  if (getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    name_of(addr, len, local_addr_, local_port_);
  }
}

SocketStream::~SocketStream() {
  shutdown(fd_, SHUT_RDWR);
  close(fd_);
}

bool SocketStream::is_readable() const {
  return buffered() > 0 || wait_for(fd_, POLLIN, read_timeout_ms_) > 0;
}

bool SocketStream::is_writable() const {
  return wait_for(fd_, POLLOUT, write_timeout_ms_) > 0;
}

ssize_t SocketStream::read(char* ptr, std::size_t size) {
  if (buffered() == 0) {
    if (wait_for(fd_, POLLIN, read_timeout_ms_) <= 0) return -1;
    if (size >= kBufferSize) {  // a large read goes straight to the caller
      ssize_t n;
      do {
        n = recv(fd_, ptr, size, 0);
      } while (n < 0 && errno == EINTR);
      return n;
    }
    ssize_t n;
    do {
      n = recv(fd_, buffer_, kBufferSize, 0);
    } while (n < 0 && errno == EINTR);
    if (n <= 0) return n;
    begin_ = 0;
    end_ = static_cast<std::size_t>(n);
  }
  const std::size_t k = std::min(size, buffered());
  std::memcpy(ptr, buffer_ + begin_, k);
  begin_ += k;
  return static_cast<ssize_t>(k);
}

ssize_t SocketStream::write(const char* ptr, std::size_t size) {
  if (!is_writable()) return -1;
  ssize_t n;
  do {
    n = send(fd_, ptr, size, MSG_NOSIGNAL);
  } while (n < 0 && errno == EINTR);
  return n;
}

void SocketStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  ip = remote_addr_;
  port = remote_port_;
}

void SocketStream::get_local_ip_and_port(std::string& ip, int& port) const {
  ip = local_addr_;
  port = local_port_;
}

}  // namespace grasp::server::detail
