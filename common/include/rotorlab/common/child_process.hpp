#pragma once
// A child process with its output redirected to files: spawn, signal, wait with a timeout, read
// what it wrote. Used by `rotorlab experiment` (which runs the stack) and by the integration
// tests. Not realtime-safe.

#include <fcntl.h>
#include <stdlib.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace rotorlab {

/// argv[0] is looked up on PATH unless it contains a slash. The destructor kills (SIGKILL) and
/// reaps a child that is still running, so that none outlives its owner.
class ChildProcess {
 public:
  /// `env`: NAME=value entries added to the child's environment. An empty path leaves that stream
  /// the parent's (the child writes to the terminal or pipe this process writes to).
  ChildProcess(const std::vector<std::string>& argv, const std::string& stdout_path, const std::string& stderr_path,
               const std::vector<std::string>& env = {})
      : stdout_path_(stdout_path), stderr_path_(stderr_path) {
    // posix_spawn, not fork: the daemon spawns its swap preflight beside a running RT thread, and
    // a fork would mark every page of the process copy-on-write (page faults on the RT thread).
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    std::vector<char*> envp;
    for (char** e = environ; *e != nullptr; ++e) {  // less those that env sets again
      const std::string_view entry(*e);
      const bool replaced = std::any_of(env.begin(), env.end(), [&](const std::string& mine) {
        const size_t eq = mine.find('=');
        return entry.size() > eq && entry.compare(0, eq + 1, mine, 0, eq + 1) == 0;
      });
      if (!replaced) envp.push_back(*e);
    }
    for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (!stdout_path.empty()) posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (!stderr_path.empty()) posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int error = posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    if (error != 0) {  // as a shell reports a program it cannot run
      pid_ = -1;
      exit_status_ = 127;
    }
  }
  ~ChildProcess() {
    if (pid_ > 0 && !exit_status_) {
      kill(pid_, SIGKILL);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  void Signal(int sig) const {
    if (pid_ > 0) kill(pid_, sig);
  }

  /// The exit status (WEXITSTATUS, or 128 + signal) if it exits within timeout_s.
  std::optional<int> WaitFor(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!exit_status_) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        exit_status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        break;
      }
      if (std::chrono::steady_clock::now() > deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return exit_status_;
  }
  [[nodiscard]] bool running() {
    if (exit_status_) return false;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
      exit_status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      return false;
    }
    return true;
  }
  [[nodiscard]] std::string Stdout() const { return ReadFile(stdout_path_); }
  [[nodiscard]] std::string Stderr() const { return ReadFile(stderr_path_); }
  [[nodiscard]] pid_t pid() const { return pid_; }

  static std::string ReadFile(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_status_;
  std::string stdout_path_, stderr_path_;
};

}  // namespace rotorlab
