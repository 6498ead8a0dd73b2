#pragma once
// One accepted TCP connection as cpp-httplib's Stream: a read buffer that outlives each request
// (so a connection can leave its HTTP thread between requests and come back with any pipelined
// bytes intact), read and write timeouts through poll(2), and the peer's and our own address
// read once per connection instead of once per request.

#include <httplib.h>

#include <chrono>
#include <cstddef>
#include <string>

namespace grasp::server::detail {

class SocketStream final : public httplib::Stream {
 public:
  /// Takes ownership of fd (closed by the destructor).
  SocketStream(int fd, std::chrono::milliseconds read_timeout,
               std::chrono::milliseconds write_timeout);
  ~SocketStream() override;
  SocketStream(const SocketStream&) = delete;
  SocketStream& operator=(const SocketStream&) = delete;

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, std::size_t size) override;
  ssize_t write(const char* ptr, std::size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  int socket() const override { return fd_; }

  /// Bytes received and not yet read by the parser (a pipelined request).
  std::size_t buffered() const { return end_ - begin_; }
  const std::string& remote_addr() const { return remote_addr_; }
  int remote_port() const { return remote_port_; }
  int local_port() const { return local_port_; }

 private:
  static constexpr std::size_t kBufferSize = 4096;
  int fd_;
  int read_timeout_ms_, write_timeout_ms_;
  std::string remote_addr_, local_addr_;
  int remote_port_ = 0, local_port_ = 0;
  char buffer_[kBufferSize];
  std::size_t begin_ = 0, end_ = 0;
};

}  // namespace grasp::server::detail
