// ConnectionWatchdog on real loopback connections, served as FairServer serves them
// (ServedConnection): a connection past its phase's limit is shut down (both ends see it) and
// reported once with its phase; one that is being handled, or whose phase has a longer limit,
// is left alone in the same checks; a connection destroyed leaves the watchdog first.
#include "connection_watchdog.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "loopback_sockets.h"
#include "served_connection.h"

namespace grasp::server::detail {
namespace {

using namespace std::chrono_literals;

using loopback::connect_loopback;
using loopback::Fd;
using loopback::listen_loopback;
using loopback::local_port;

/// A client connection to port and the server's end of it, accepted and served.
struct Connection {
  Fd client;
  std::unique_ptr<ServedConnection> served;  ///< owns the server's end
  int client_port = -1;  ///< the watchdog's peer port ("127.0.0.1:<client_port>")
  std::string peer() const { return "127.0.0.1:" + std::to_string(client_port); }
  int server_fd() const { return served->stream.socket(); }
};

bool connect_to(int port, int listener, Connection& c) {
  c.client.fd = connect_loopback(port);
  if (c.client.fd < 0) return false;
  c.client_port = local_port(c.client.fd);
  const int fd = accept(listener, nullptr, nullptr);
  if (fd < 0) return false;
  c.served = std::make_unique<ServedConnection>(fd, 5s, 5s);
  return true;
}

/// True when a read on fd would report EOF (the peer shut down or the socket was shut down
/// here), waiting at most timeout for it.
bool sees_eof(int fd, std::chrono::milliseconds timeout) {
  pollfd p{fd, POLLIN, 0};
  if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
  char byte = 0;
  return recv(fd, &byte, 1, MSG_DONTWAIT) == 0;
}

/// The cuts the watchdog reports, and a wait for one of them.
struct Cuts {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::pair<std::string, std::string>> seen;  ///< peer, phase
  ConnectionWatchdog::OnCut callback() {
    return [this](const std::string& peer, const char* phase) {
      {
        const std::lock_guard<std::mutex> lock(mutex);
        seen.emplace_back(peer, phase);
      }
      cv.notify_all();
    };
  }
  bool wait_for(const std::string& peer, std::chrono::seconds timeout) {
    std::unique_lock<std::mutex> lock(mutex);
    return cv.wait_for(lock, timeout, [&] {
      for (const auto& s : seen) {
        if (s.first == peer) return true;
      }
      return false;
    });
  }
  std::vector<std::pair<std::string, std::string>> all() {
    const std::lock_guard<std::mutex> lock(mutex);
    return seen;
  }
};

using CutList = std::vector<std::pair<std::string, std::string>>;

/// A loopback listener, its watchdog and the cuts it reports.
class Watchdog : public ::testing::Test {
 protected:
  void SetUp() override {
    port_ = listen_loopback(listener_);
    ASSERT_GT(port_, 0);
  }
  /// A connection accepted on the listener and watched.
  void connect(Connection& c) {
    ASSERT_TRUE(connect_to(port_, listener_.fd, c));
    c.served->watch(watchdog_);
  }
  void start(ConnectionWatchdog::Limits limits) { watchdog_.start(limits, cuts_.callback()); }

  Fd listener_;
  int port_ = -1;
  Cuts cuts_;
  ConnectionWatchdog watchdog_;  ///< stops before the cuts go; outlives the connections of a test
};

TEST_F(Watchdog, CutsASlowRequestsHeadersAndSparesOneBeingHandled) {
  Connection slow, handled, in_body;
  connect(slow);
  connect(handled);
  connect(in_body);
  watchdog_.handling(*handled.served);
  watchdog_.body_phase(*in_body.served);
  start({.headers = 150ms, .body = 60s, .tick = 20ms});
  ASSERT_TRUE(cuts_.wait_for(slow.peer(), 20s)) << "the slow connection was never cut";
  watchdog_.stop();  // no scan after this: what was cut is in cuts_
  // All three were watched since before the first check, so the check that cut the slow one
  // found the other two past the header limit as well.
  EXPECT_EQ(cuts_.all(), (CutList{{slow.peer(), "headers"}}));
  EXPECT_TRUE(sees_eof(slow.client.fd, 5s));  // the client sees the server's end go
  EXPECT_TRUE(sees_eof(slow.server_fd(), 0ms));
  EXPECT_FALSE(sees_eof(handled.client.fd, 0ms));
  EXPECT_FALSE(sees_eof(in_body.client.fd, 0ms));
  // The untouched connections still carry bytes.
  ASSERT_EQ(send(handled.client.fd, "x", 1, 0), 1);
  char byte = 0;
  EXPECT_EQ(recv(handled.server_fd(), &byte, 1, 0), 1);
  EXPECT_EQ(byte, 'x');
}

TEST_F(Watchdog, CutsASlowBodyAndSparesAConnectionAwaitingHeaders) {
  Connection body, idle;
  connect(body);
  connect(idle);
  start({.headers = 60s, .body = 150ms, .tick = 20ms});
  watchdog_.body_phase(*body.served);
  ASSERT_TRUE(cuts_.wait_for(body.peer(), 20s)) << "the slow body was never cut";
  watchdog_.stop();
  EXPECT_EQ(cuts_.all(), (CutList{{body.peer(), "body"}}));
  EXPECT_TRUE(sees_eof(body.client.fd, 5s));
  EXPECT_FALSE(sees_eof(idle.client.fd, 0ms));
}

TEST_F(Watchdog, AnsweredRestartsTheHeaderClock) {
  // answered() puts a connection back to awaiting headers from now: with a header limit of
  // 500 ms, one answered every 10 ms keeps its connection while a silent one is cut.
  Connection silent, busy;
  connect(silent);
  connect(busy);
  start({.headers = 500ms, .body = 60s, .tick = 20ms});
  const auto until = std::chrono::steady_clock::now() + 20s;
  bool cut = false;
  while (!cut && std::chrono::steady_clock::now() < until) {
    watchdog_.answered(*busy.served);  // a request answered each 10 ms
    std::unique_lock<std::mutex> lock(cuts_.mutex);
    cut = cuts_.cv.wait_for(lock, 10ms, [&] { return !cuts_.seen.empty(); });
  }
  ASSERT_TRUE(cut) << "the silent connection was never cut";
  watchdog_.stop();
  EXPECT_EQ(cuts_.all(), (CutList{{silent.peer(), "headers"}}));
  EXPECT_FALSE(sees_eof(busy.client.fd, 0ms));
}

TEST_F(Watchdog, StopsAndRestarts) {
  watchdog_.stop();  // before any start: nothing to stop
  start({.headers = 60s, .body = 60s, .tick = 10ms});
  watchdog_.stop();
  watchdog_.stop();
  start({.headers = 100ms, .body = 60s, .tick = 10ms});
  Connection c;
  connect(c);
  EXPECT_TRUE(cuts_.wait_for(c.peer(), 20s));
}

TEST_F(Watchdog, AConnectionDestroyedIsNeverCut) {
  // A connection closed before its limit leaves the watchdog as it goes: the descriptor number,
  // reused by the next connection accepted, is not shut down for the old one's phase.
  Connection old_one;
  connect(old_one);
  start({.headers = 200ms, .body = 60s, .tick = 10ms});
  old_one.served.reset();  // closed at once, within its header limit
  Connection next;
  ASSERT_TRUE(connect_to(port_, listener_.fd, next));  // not watched: may reuse the descriptor
  Connection witness;
  connect(witness);  // watched: cut once the header limit passes
  ASSERT_TRUE(cuts_.wait_for(witness.peer(), 20s));
  watchdog_.stop();
  EXPECT_EQ(cuts_.all(), (CutList{{witness.peer(), "headers"}}));
  EXPECT_FALSE(sees_eof(next.client.fd, 0ms));
}

}  // namespace
}  // namespace grasp::server::detail
