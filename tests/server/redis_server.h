#pragma once
// A real redis-server (Debian's /usr/bin/redis-server) on a free loopback port, for the tests of
// the shared cache level: started in the foreground with no persistence, awaited by its
// "Ready to accept connections" line (tests/support/child_process.h), stopped (or paused, or
// killed).

#include <fcntl.h>
#include <hiredis/hiredis.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "child_process.h"  // tests/support

namespace grasp::server::testing {

inline constexpr const char* kRedisServer = "/usr/bin/redis-server";

/// A TCP port of 127.0.0.1 that was free a moment ago.
inline int free_loopback_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  int port = -1;
  if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
    port = ntohs(a.sin_port);
  }
  close(s);
  return port;
}

struct ContextFree {
  void operator()(redisContext* c) const { redisFree(c); }
};
using Context = std::unique_ptr<redisContext, ContextFree>;

/// A plain hiredis connection for the test's own checks (TTL, keys), 1 s timeouts.
inline Context redis_connect(int port) {
  const timeval tv{1, 0};
  Context c(redisConnectWithTimeout("127.0.0.1", port, tv));
  if (!c || c->err) return nullptr;
  redisSetTimeout(c.get(), tv);
  return c;
}

/// One command's reply as text ("(nil)", the integer, the string, or "ERR ...").
inline std::string redis_command(int port, const std::vector<std::string>& args) {
  Context c = redis_connect(port);
  if (!c) return "(no connection)";
  std::vector<const char*> argv;
  std::vector<std::size_t> lens;
  for (const std::string& a : args) {
    argv.push_back(a.data());
    lens.push_back(a.size());
  }
  auto* r = static_cast<redisReply*>(
      redisCommandArgv(c.get(), static_cast<int>(argv.size()), argv.data(), lens.data()));
  if (!r) return "(io error)";
  std::string out;
  switch (r->type) {
    case REDIS_REPLY_NIL:
      out = "(nil)";
      break;
    case REDIS_REPLY_INTEGER:
      out = std::to_string(r->integer);
      break;
    case REDIS_REPLY_ERROR:
      out = "ERR " + std::string(r->str, r->len);
      break;
    default:
      out = r->str ? std::string(r->str, r->len) : "";
  }
  freeReplyObject(r);
  return out;
}

class RedisServer {
 public:
  /// port 0: a free one.
  explicit RedisServer(int port = 0) : port_(port > 0 ? port : free_loopback_port()) { start(); }
  RedisServer(const RedisServer&) = delete;
  RedisServer& operator=(const RedisServer&) = delete;

  int port() const { return port_; }
  std::string url() const { return "redis://127.0.0.1:" + std::to_string(port_) + "/0"; }
  bool available() const { return access(kRedisServer, X_OK) == 0; }
  bool running() const { return child_ != nullptr; }

  /// Starts it (again, on the same port) and waits (at most 10 s) for its "Ready to accept
  /// connections" line.
  bool start() {
    if (child_ || !available()) return child_ != nullptr;
    child_ = std::make_unique<grasp::testing::ChildProcess>(std::vector<std::string>{
        kRedisServer, "--port", std::to_string(port_), "--bind", "127.0.0.1", "--save", "",
        "--appendonly", "no", "--daemonize", "no", "--protected-mode", "no"});
    if (child_->wait_for_line("Ready to accept connections", std::chrono::seconds(10))) return true;
    child_.reset();
    return false;
  }

  /// SIGKILL and reap: Redis is gone at once (connections refused).
  void kill_now() { signal_and_reap(SIGKILL); }
  void stop() { signal_and_reap(SIGTERM); }
  /// SIGSTOP / SIGCONT: a Redis that accepts connections and never answers.
  void pause() const { child_->pause(); }
  void resume() const { child_->resume(); }

 private:
  void signal_and_reap(int sig) {
    if (child_) child_->stop(sig);
    child_.reset();
  }

  int port_;
  std::unique_ptr<grasp::testing::ChildProcess> child_;
};

}  // namespace grasp::server::testing
