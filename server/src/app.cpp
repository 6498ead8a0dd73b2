// run_graspd: the graspd program around grasp::server::Server.

#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "event_log.h"
#include "grasp/server/server.h"
#include "memory_return.h"

namespace grasp::server {
namespace {

/// SIGTERM / SIGINT, handled by a thread of their own through sigtimedwait: no signal handler
/// touches the server. First signal: readiness 503, no new sweeps, wait for the admitted
/// sweeps (at most --max-deadline-ms + 1 s, then they are cancelled), stop. A second signal
/// cancels the sweeps at once.
class SignalThread {
 public:
  SignalThread(Server& server, const sigset_t& set, const detail::EventLog& log)
      : server_(server), set_(set), log_(log), thread_([this] { run(); }) {}
  ~SignalThread() {
    done_.store(true);
    thread_.join();
  }

 private:
  void run() {
    bool draining = false;
    auto give_up = std::chrono::steady_clock::time_point::max();
    const auto grace = std::chrono::milliseconds(server_.config().max_deadline_ms + 1000);
    while (!done_.load()) {
      timespec tick{0, 50'000'000};  // 50 ms: also how soon the drain notices idle workers
      siginfo_t info{};
      const int sig = sigtimedwait(&set_, &info, &tick);
      if (sig == SIGTERM || sig == SIGINT) {
        if (!draining) {
          draining = true;
          give_up = std::chrono::steady_clock::now() + grace;
          log_.info("draining", {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}});
          server_.begin_drain();
        } else {
          log_.warn("cancelling_sweeps", {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}});
          server_.cancel_sweeps();
        }
      }
      if (!draining || stopped_) continue;
      if (std::chrono::steady_clock::now() >= give_up) {
        log_.warn("cancelling_sweeps",
                  {{"reason", "drain took longer than --max-deadline-ms + 1 s"}});
        server_.cancel_sweeps();
        give_up = std::chrono::steady_clock::time_point::max();
      }
      if (server_.wait_sweeps_idle(std::chrono::milliseconds(0))) {
        log_.info("stopping", {{"reason", "no sweep left"}});
        server_.stop();
        stopped_ = true;
      }
    }
  }

  Server& server_;
  sigset_t set_;
  const detail::EventLog& log_;
  std::atomic<bool> done_{false};
  bool stopped_ = false;
  std::thread thread_;
};

/// Raises the soft limit on open descriptors to the hard one (often 1 024 of 524 288): each
/// connection, idle or not, is one. Returns the limit in force.
long raise_open_file_limit() {
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) != 0) return -1;
  if (r.rlim_cur < r.rlim_max) {
    rlimit raised = r;
    raised.rlim_cur = r.rlim_max;
    if (setrlimit(RLIMIT_NOFILE, &raised) == 0) r = raised;
  }
  return r.rlim_cur == RLIM_INFINITY ? -1 : static_cast<long>(r.rlim_cur);
}

}  // namespace

int run_graspd(int argc, char** argv, const Hooks& hooks) {
  // Before any thread starts: every thread inherits the mask, so only sigtimedwait sees them.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a client that hangs up must not end the process

  const std::vector<std::string> args(argv + (argc > 0 ? 1 : 0), argv + argc);
  const ParsedConfig parsed = parse_config(args, graspd_environment());
  if (!parsed.error.empty()) {
    std::cerr << "graspd: " << parsed.error << "\n(graspd --help lists every flag)\n";
    return 2;
  }
  if (!parsed.config) {
    std::cout << parsed.output;
    return 0;
  }

  const Config config = parsed.config->resolved();
  // Before any thread starts: 2 arenas per core instead of glibc's 8 (memory_return.h).
  detail::cap_malloc_arenas(
      static_cast<int>(2 * std::max(1u, std::thread::hardware_concurrency())));
  auto logger = detail::make_stderr_logger(config.log_format);
  spdlog::set_default_logger(logger);
  const detail::EventLog log(config.log_format, logger);

  const long open_files = raise_open_file_limit();
  Hooks with_ready_line = hooks;
  with_ready_line.on_ready = [on_ready = hooks.on_ready] {
    // The second machine-readable line: tests and scripts wait for it instead of polling.
    std::cout << "graspd ready" << std::endl;
    if (on_ready) on_ready();
  };
  Server server(config, with_ready_line);
  const int port = server.bind();
  if (port <= 0) {
    log.error("bind_failed",
              {{"host", config.host}, {"port", config.port}, {"errno", std::strerror(errno)}});
    std::cerr << "graspd: cannot listen on " << config.host << ":" << config.port
              << " (in use, or not an address of this machine): pick another --host / --port\n";
    return 1;
  }
  log.info("listening", {{"host", config.host},
                         {"port", port},
                         {"workers", config.workers},
                         {"queue_depth", config.queue_depth},
                         {"http_threads", config.http_threads},
                         {"open_files", open_files},
                         {"auth", config.api_token.empty() ? "none" : "bearer"}});
  // One machine-readable line on stdout (tests and scripts read the port from it).
  std::cout << "graspd listening on " << config.host << ":" << port << std::endl;

  bool ok = false;
  {
    const SignalThread signals(server, set, log);
    ok = server.listen();
  }
  log.info("exit", {{"clean", ok}});
  return ok ? 0 : 1;
}

}  // namespace grasp::server
