#pragma once
/// A program of the test's own (graspd, redis-server) as a child process whose stdout is read a
/// line at a time, so a test waits for the line that says the child is listening or ready
/// instead of polling it: wait_for_line() returns as soon as a matching line arrives (or the
/// child's stdout ends, or the timeout passes). Stopped with a signal and reaped by the owner.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace grasp::testing {

class ChildProcess {
 public:
  /// Starts argv[0] with argv (argv[0] a path); its stdout is read, stderr inherited.
  explicit ChildProcess(std::vector<std::string> argv) {
    int fds[2];
    if (argv.empty() || pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      std::vector<char*> args;
      args.reserve(argv.size() + 1);
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    close(fds[1]);
    std::FILE* out = fdopen(fds[0], "r");
    // Reads every line, also after the ones waited for, so the child never blocks on a full pipe.
    reader_ = std::thread([this, out] {
      char buf[1024];
      while (out != nullptr && std::fgets(buf, sizeof buf, out) != nullptr) {
        std::string line(buf);
        if (!line.empty() && line.back() == '\n') line.pop_back();
        const std::lock_guard<std::mutex> lock(mutex_);
        lines_.push_back(std::move(line));
        cv_.notify_all();
      }
      if (out != nullptr) std::fclose(out);
      const std::lock_guard<std::mutex> lock(mutex_);
      ended_ = true;
      cv_.notify_all();
    });
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() {
    stop(SIGTERM);
    if (reader_.joinable()) reader_.join();
  }

  pid_t pid() const { return pid_; }

  /// The first stdout line (from line `from` on) that contains `part`, waiting at most timeout
  /// for it; nullopt when the output ends or the time passes without one. *index, if given,
  /// receives the line's index (for a later wait from the line after it).
  std::optional<std::string> wait_for_line(std::string_view part, std::chrono::milliseconds timeout,
                                           std::size_t from = 0, std::size_t* index = nullptr) {
    std::unique_lock<std::mutex> lock(mutex_);
    std::optional<std::string> found;
    cv_.wait_for(lock, timeout, [&] {
      for (std::size_t k = from; k < lines_.size(); ++k) {
        if (lines_[k].find(part) != std::string::npos) {
          found = lines_[k];
          if (index != nullptr) *index = k;
          return true;
        }
      }
      return ended_;
    });
    return found;
  }

  /// Sends sig (once) and reaps the child; its exit status (-1 when there was none).
  int stop(int sig) {
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGCONT);  // a paused child still gets its signal
    ::kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }
  /// SIGSTOP / SIGCONT: a child that keeps its sockets open and answers nothing.
  void pause() const { ::kill(pid_, SIGSTOP); }
  void resume() const { ::kill(pid_, SIGCONT); }

 private:
  pid_t pid_ = -1;
  std::thread reader_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::string> lines_;
  bool ended_ = false;
};

}  // namespace grasp::testing
