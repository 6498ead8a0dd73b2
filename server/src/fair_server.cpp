#include "fair_server.h"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>

namespace grasp::server::detail {
namespace {

using Clock = std::chrono::steady_clock;

/// Listen backlog; Linux caps it at net.core.somaxconn (4096 by default since 5.4).
constexpr int kListenBacklog = 4096;

thread_local ServedConnection* t_current = nullptr;

/// Whether bytes (or the peer's close) are there to read now.
bool readable_now(int fd) {
  pollfd p{fd, POLLIN, 0};
  return poll(&p, 1, 0) > 0;
}

}  // namespace

ServedConnection* this_connection() {
  return t_current;
}

void ServedConnection::watch(ConnectionWatchdog& w) {
  watchdog = &w;
  w.opened(*this);
}

ServedConnection::~ServedConnection() {
  if (watchdog != nullptr) watchdog->closed(*this);
}

FairServer::FairServer(Options options)
    : options_(options),
      idle_(
          [this](Ptr c) {
            BoundedTaskQueue* q = queue_.load();
            if (q == nullptr || stopping_.load()) return finish(std::move(c));
            q->resume([this, p = c.release()] { run(Ptr(p)); });
          },
          [this](Ptr c) { finish(std::move(c)); }) {
  new_task_queue = [this] {
    // Short of threads once every thread serves a connection and another waits for one. Measured
    // against short at three quarters busy (bench/README.md, "Connection fairness"): that parked
    // connections nobody waited for and cost the 64-connection hits p50 and hits/s.
    auto* q = new BoundedTaskQueue(options_.threads, options_.queue_capacity, options_.threads + 1,
                                   queued_, busy_, open_);
    // However the accept loop ends, the idle lot stops before the queue it resumes into goes.
    q->set_before_shutdown([this] {
      stop_idle();
      const std::lock_guard<std::mutex> lock(queue_mutex_);
      queue_.store(nullptr);
    });
    queue_.store(q);
    return q;
  };
  using std::chrono::duration_cast;
  using std::chrono::seconds;
  // cpp-httplib writes these into each answer's Keep-Alive header; the loop below applies them.
  set_keep_alive_timeout(std::max<time_t>(1, duration_cast<seconds>(options_.keep_alive).count()));
  set_keep_alive_max_count(options_.keep_alive_max);
}

FairServer::~FairServer() {
  stop_idle();
}

bool FairServer::serve() {
  const socket_t listening = svr_sock_;
  if (listening != INVALID_SOCKET) ::listen(listening, kListenBacklog);
  idle_.start();
  const bool ok = listen_after_bind();
  stop_idle();  // the queue is gone: its before_shutdown hook has stopped the lot already
  return ok;
}

void FairServer::stop_idle() {
  stopping_.store(true);
  {
    const std::lock_guard<std::mutex> lock(queue_mutex_);
    if (BoundedTaskQueue* q = queue_.load()) q->close_idle();
  }
  idle_.stop();
}

FairServer::Stats FairServer::stats() const {
  Stats s;
  s.open = open_.load();
  s.idle = idle_.size();
  s.busy = busy_.load();
  s.queued = queued_.load();
  s.parked_total = parked_total_.load();
  s.client_limit_total = client_limit_total_.load();
  return s;
}

bool FairServer::process_and_close_socket(socket_t sock) {
  auto c = std::make_unique<ServedConnection>(sock, options_.read_timeout, options_.write_timeout);
  c->idle_since = Clock::now();
  c->watch(watchdog_);
  admit(*c);
  run(std::move(c));
  return true;
}

bool FairServer::admit(ServedConnection& c) {
  if (options_.client_connections == 0) return true;
  const std::lock_guard<std::mutex> lock(clients_mutex_);
  std::size_t& n = clients_[c.stream.remote_addr()];
  if (n >= options_.client_connections) {
    c.over_limit = true;
    client_limit_total_.fetch_add(1);
    return false;
  }
  ++n;
  c.counted = true;
  return true;
}

bool FairServer::wait_for_request(ServedConnection& c, bool* expired) const {
  if (c.stream.buffered() > 0) return true;
  const int fd = c.stream.socket();
  BoundedTaskQueue* q = queue_.load();
  const auto deadline = c.idle_since + options_.keep_alive;
  // One past its address's limit never holds a thread while it idles.
  if (c.over_limit) return readable_now(fd);
  for (;;) {
    if (stopping_.load(std::memory_order_relaxed)) {
      *expired = true;
      return false;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      *expired = true;
      return false;
    }
    pollfd p[2] = {{fd, POLLIN, 0}, {q ? q->pressure_fd() : -1, POLLIN, 0}};
    const int n = poll(p, 2, static_cast<int>(left.count()));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      *expired = true;
      return false;
    }
    if (p[0].revents != 0) return true;   // a request, or the peer's close: process_request sees
    if (p[1].revents != 0) return false;  // short of threads: park
  }
}

void FairServer::run(Ptr c) {
  BoundedTaskQueue* q = queue_.load();
  for (;;) {
    bool expired = false;
    if (!wait_for_request(*c, &expired)) {
      if (expired) return finish(std::move(c));
      return park(std::move(c));
    }
    const bool last = c->over_limit || c->requests + 1 >= options_.keep_alive_max ||
                      stopping_.load() || svr_sock_ == INVALID_SOCKET;
    bool closed = false;
    t_current = c.get();
    const bool ok = process_request(c->stream, last, closed, nullptr);
    t_current = nullptr;
    ++c->requests;
    c->idle_since = Clock::now();
    if (!ok || closed || last) return finish(std::move(c));
    if (q != nullptr && q->waiting() > 0) {
      // Others wait for a thread: this connection's next request queues behind theirs.
      if (c->stream.buffered() > 0 || readable_now(c->stream.socket())) {
        q->resume([this, p = c.release()] { run(Ptr(p)); });
        return;
      }
      return park(std::move(c));
    }
  }
}

void FairServer::park(Ptr c) {
  parked_total_.fetch_add(1, std::memory_order_relaxed);
  const auto deadline = c->idle_since + options_.keep_alive;
  idle_.park(std::move(c), deadline);
}

void FairServer::finish(Ptr c) {
  if (c->counted) {
    const std::lock_guard<std::mutex> lock(clients_mutex_);
    const auto it = clients_.find(c->stream.remote_addr());
    if (it != clients_.end() && --it->second == 0) clients_.erase(it);
  }
  c.reset();  // shuts the socket down and closes it
  open_.fetch_sub(1, std::memory_order_relaxed);
}

}  // namespace grasp::server::detail
