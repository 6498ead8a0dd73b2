// httplib_floor: the HTTP floor under graspd's cache hits. The same cpp-httplib 0.11.4 with
// graspd's connection settings (64 threads, TCP_NODELAY, keep-alive 2 s / 1000 requests), whose
// POST /v1/grasps answers a fixed JSON body of the size graspd's hit answer has, with no other
// work. `FLOOR=1 bench/load.sh` drives it with the same wrk runs as graspd (bench/README.md).
//
//   httplib_floor BODY_BYTES [THREADS]   listens on a free 127.0.0.1 port, prints it, runs until
//                                         SIGTERM or SIGINT
#include <httplib.h>
#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: httplib_floor BODY_BYTES [THREADS]\n");
    return 2;
  }
  const std::size_t bytes = std::strtoul(argv[1], nullptr, 10);
  const std::size_t threads = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 64;
  if (bytes < 2 || bytes > (64u << 20) || threads < 1 || threads > 4096) {
    std::fprintf(stderr, "httplib_floor: BODY_BYTES in [2, 64M], THREADS in [1, 4096]\n");
    return 2;
  }
  // A JSON object of exactly `bytes` bytes: {"pad":"xxx...x"}.
  std::string body = "{\"pad\":\"";
  body.append(bytes > body.size() + 2 ? bytes - body.size() - 2 : 0, 'x');
  body += "\"}";
  body.resize(bytes, ' ');

  httplib::Server server;
  server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  server.set_tcp_nodelay(true);
  server.set_keep_alive_timeout(2);
  server.set_keep_alive_max_count(1000);
  server.Post("/v1/grasps", [&body](const httplib::Request&, httplib::Response& res) {
    res.set_content(body, "application/json");
  });
  server.Get("/livez", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("{\"status\":\"ok\"}", "application/json");
  });

  // SIGTERM / SIGINT stop the server from a thread of their own (sigwait).
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  std::thread stopper([&] {
    int sig = 0;
    sigwait(&stop, &sig);
    server.stop();
  });

  const int port = server.bind_to_any_port("127.0.0.1");
  if (port <= 0) {
    std::fprintf(stderr, "httplib_floor: cannot bind 127.0.0.1\n");
    return 1;
  }
  std::printf("httplib_floor listening on 127.0.0.1:%d\n", port);
  std::fflush(stdout);
  const bool ok = server.listen_after_bind();
  kill(getpid(), SIGTERM);  // ends the stopper if the listen ended without a signal
  stopper.join();
  return ok ? 0 : 1;
}
