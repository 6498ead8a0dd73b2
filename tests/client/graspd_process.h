#pragma once
/// The real graspd (GRASPD_PATH) as a child process on an ephemeral loopback port: started with
/// --port 0, the port read from its "graspd listening on HOST:PORT" line, ended with SIGTERM.

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "grasp/client/client.h"

namespace grasp::testing {

class GraspdProcess {
 public:
  explicit GraspdProcess(std::vector<std::string> extra) {
    std::vector<std::string> args = {GRASPD_PATH, "--host", "127.0.0.1", "--port", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(fds[1]);
    out_ = fdopen(fds[0], "r");
    char line[512];
    while (out_ != nullptr && std::fgets(line, sizeof line, out_) != nullptr) {
      const std::string s(line);
      const std::string marker = "graspd listening on ";
      if (s.rfind(marker, 0) == 0) {
        const auto colon = s.rfind(':');
        port_ = std::stoi(s.substr(colon + 1));
        break;
      }
    }
    // Keep draining stdout so the server never blocks on a full pipe.
    drain_ = std::thread([f = out_] {
      char buf[512];
      while (f != nullptr && std::fgets(buf, sizeof buf, f) != nullptr) {
      }
    });
  }
  GraspdProcess(const GraspdProcess&) = delete;
  GraspdProcess& operator=(const GraspdProcess&) = delete;

  ~GraspdProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
    if (drain_.joinable()) drain_.join();
    if (out_ != nullptr) std::fclose(out_);
  }

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }

  /// Polls /readyz for up to 30 s.
  bool wait_ready() const {
    ClientOptions o;
    o.base_url = url();
    const Client c(o);
    for (int k = 0; k < 300; ++k) {
      if (c.readyz()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::FILE* out_ = nullptr;
  std::thread drain_;
};

}  // namespace grasp::testing
