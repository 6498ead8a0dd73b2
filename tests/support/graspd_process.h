#pragma once
/// The real graspd (GRASPD_PATH, defined by the test target) as a child process on an ephemeral
/// loopback port: started with --port 0, the port read from its "graspd listening on HOST:PORT"
/// line, ready once it prints "graspd ready" (the warm-up plan has run), ended with SIGTERM.

#include <chrono>
#include <csignal>
#include <string>
#include <vector>

#include "child_process.h"

namespace grasp::testing {

class GraspdProcess {
 public:
  explicit GraspdProcess(std::vector<std::string> extra) : child_(args(std::move(extra))) {
    const auto line =
        child_.wait_for_line("graspd listening on ", std::chrono::seconds(30), 0, &listening_line_);
    if (line) port_ = std::stoi(line->substr(line->rfind(':') + 1));
  }

  int port() const { return port_; }
  pid_t pid() const { return child_.pid(); }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }

  /// Waits (at most timeout) for the "graspd ready" line.
  bool wait_ready(std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    return port_ > 0 && child_.wait_for_line("graspd ready", timeout, listening_line_ + 1);
  }

  /// SIGTERM (or sig) and its exit status.
  int stop(int sig = SIGTERM) { return child_.stop(sig); }

 private:
  static std::vector<std::string> args(std::vector<std::string> extra) {
    std::vector<std::string> a = {GRASPD_PATH, "--host", "127.0.0.1", "--port", "0"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  ChildProcess child_;
  std::size_t listening_line_ = 0;
  int port_ = 0;
};

}  // namespace grasp::testing
