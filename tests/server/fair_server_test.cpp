// The pieces of connection fairness (fair_server.h): the HTTP queue's "short of threads" flag
// and its eventfd, the idle-connection lot, and the socket stream that keeps pipelined bytes.
// The whole loop is tested over real sockets in tests/integration/fairness_test.py.

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <future>
#include <memory>
#include <mutex>
#include <string>

#include "idle_connections.h"
#include "live_server.h"  // tests/support
#include "served_connection.h"
#include "socket_stream.h"
#include "task_queue.h"

namespace grasp::server::detail {
namespace {

using namespace std::chrono_literals;

bool readable(int fd) {
  pollfd p{fd, POLLIN, 0};
  return poll(&p, 1, 0) > 0;
}

/// Jobs that block until released, to hold HTTP threads.
class Gate {
 public:
  void wait() {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait(lock, [this] { return open_; });
  }
  void open() {
    {
      const std::lock_guard<std::mutex> lock(m_);
      open_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool open_ = false;
};

using grasp::testing::eventually;

TEST(BoundedTaskQueue, ShortAtTheHighWaterMarkUntilHalfOfItWithAReadableEventfd) {
  std::atomic<std::size_t> queued{0}, busy{0}, open{0};
  BoundedTaskQueue q(4, 16, 3, queued, busy, open);
  ASSERT_GE(q.pressure_fd(), 0);
  Gate gate[4];
  std::atomic<int> started{0};
  for (int k = 0; k < 2; ++k) q.enqueue([&, k] { ++started, gate[k].wait(); });
  ASSERT_TRUE(eventually([&] { return busy.load() == 2; }));
  EXPECT_FALSE(q.short_of_threads());
  EXPECT_FALSE(readable(q.pressure_fd()));
  q.enqueue([&] { ++started, gate[2].wait(); });  // 3 busy: the high-water mark
  ASSERT_TRUE(eventually([&] { return busy.load() == 3; }));
  EXPECT_TRUE(q.short_of_threads());
  EXPECT_TRUE(readable(q.pressure_fd()));
  gate[0].open();  // 2 busy: above half the mark, still short
  ASSERT_TRUE(eventually([&] { return busy.load() == 2; }));
  EXPECT_TRUE(q.short_of_threads());
  gate[1].open();  // 1 busy: half of 3 rounds down to 1
  ASSERT_TRUE(eventually([&] { return busy.load() == 1; }));
  EXPECT_FALSE(q.short_of_threads());
  EXPECT_FALSE(readable(q.pressure_fd()));
  gate[2].open();
  q.shutdown();
  EXPECT_EQ(open.load(), 3u);  // one per enqueue(): new connections
  EXPECT_EQ(started.load(), 3);
}

TEST(BoundedTaskQueue, ResumedJobsNeverWaitAndCloseIdleStaysShort) {
  std::atomic<std::size_t> queued{0}, busy{0}, open{0};
  BoundedTaskQueue q(1, 1, 1, queued, busy, open);
  Gate gate;
  std::atomic<int> ran{0};
  q.enqueue([&] { gate.wait(); });
  ASSERT_TRUE(eventually([&] { return busy.load() == 1; }));
  q.enqueue([&] { ++ran; });                             // fills the capacity of 1
  for (int k = 0; k < 5; ++k) q.resume([&] { ++ran; });  // past it, at once
  EXPECT_EQ(q.waiting(), 6u);
  q.close_idle();
  gate.open();
  ASSERT_TRUE(eventually([&] { return ran.load() == 6; }));
  EXPECT_TRUE(q.short_of_threads());  // for good once closing
  EXPECT_TRUE(readable(q.pressure_fd()));
  int hooked = 0;
  q.set_before_shutdown([&] { ++hooked; });
  q.shutdown();
  q.shutdown();
  EXPECT_EQ(hooked, 1);        // once, before the threads are joined
  EXPECT_EQ(open.load(), 2u);  // resume() is not a new connection
}

struct Pair {
  int a = -1, b = -1;
  Pair() {
    int fds[2];
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, fds) == 0) a = fds[0], b = fds[1];
  }
  ~Pair() {
    if (b >= 0) close(b);
  }
};

std::unique_ptr<ServedConnection> served(int fd) {
  return std::make_unique<ServedConnection>(fd, 1000ms, 1000ms);
}

TEST(IdleConnections, AParkedConnectionComesBackWhenBytesArrive) {
  std::promise<ServedConnection*> back;
  std::atomic<int> expired{0};
  IdleConnections lot([&](IdleConnections::Ptr c) { back.set_value(c.release()); },
                      [&](IdleConnections::Ptr) { ++expired; });
  lot.start();
  Pair p;
  ASSERT_GE(p.a, 0);
  auto c = served(p.a);
  ServedConnection* raw = c.get();
  lot.park(std::move(c), std::chrono::steady_clock::now() + 10s);
  EXPECT_EQ(lot.size(), 1u);
  auto future = back.get_future();
  EXPECT_EQ(future.wait_for(100ms), std::future_status::timeout);  // nothing sent: stays parked
  ASSERT_EQ(write(p.b, "GET", 3), 3);
  ASSERT_EQ(future.wait_for(5s), std::future_status::ready);
  std::unique_ptr<ServedConnection> returned(future.get());
  EXPECT_EQ(returned.get(), raw);
  EXPECT_EQ(lot.size(), 0u);
  char got[3];
  EXPECT_EQ(returned->stream.read(got, 3), 3);  // the bytes are still there to read
  EXPECT_EQ(std::string(got, 3), "GET");
  lot.stop();
  EXPECT_EQ(expired.load(), 0);
}

TEST(IdleConnections, PastItsDeadlineAConnectionIsClosedAndStopClosesTheRest) {
  std::atomic<int> ready{0}, expired{0};
  IdleConnections lot([&](IdleConnections::Ptr) { ++ready; },
                      [&](IdleConnections::Ptr) { ++expired; });
  lot.start();
  Pair soon, later;
  const auto now = std::chrono::steady_clock::now();
  lot.park(served(soon.a), now + 50ms);
  lot.park(served(later.a), now + 60s);
  ASSERT_TRUE(eventually([&] { return expired.load() == 1; }));
  // Its socket is closed: the peer reads EOF.
  char byte;
  EXPECT_EQ(read(soon.b, &byte, 1), 0);
  EXPECT_EQ(lot.size(), 1u);
  lot.stop();
  EXPECT_EQ(expired.load(), 2);
  EXPECT_EQ(read(later.b, &byte, 1), 0);
  Pair after;
  lot.park(served(after.a), now + 60s);  // after stop(): closed at once
  EXPECT_EQ(expired.load(), 3);
  EXPECT_EQ(ready.load(), 0);
}

TEST(SocketStream, KeepsPipelinedBytesAcrossReadsAndTimesOut) {
  Pair p;
  SocketStream s(p.a, 100ms, 100ms);
  ASSERT_EQ(write(p.b, "GET / HTTP/1.1\r\n\r\nGET /x", 24), 24);
  char line[18];
  ASSERT_EQ(s.read(line, 18), 18);
  EXPECT_EQ(std::string(line, 18), "GET / HTTP/1.1\r\n\r\n");
  EXPECT_EQ(s.buffered(), 6u);  // the next request's first bytes
  EXPECT_TRUE(s.is_readable());
  char rest[6];
  ASSERT_EQ(s.read(rest, 6), 6);
  EXPECT_EQ(s.buffered(), 0u);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(s.read(rest, 1), -1);  // nothing more within the read timeout
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 90ms);
  EXPECT_EQ(s.write("HTTP/1.1 200 OK\r\n", 17), 17);
  char answer[17];
  EXPECT_EQ(read(p.b, answer, 17), 17);
}

}  // namespace
}  // namespace grasp::server::detail
