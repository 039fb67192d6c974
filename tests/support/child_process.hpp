#pragma once
// Real processes for integration tests: spawn with output redirected to files, signal, and wait
// with a timeout. Not realtime-safe (test support only).

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace rotorlab::testing {

class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::string& stdout_path, const std::string& stderr_path)
      : stdout_path_(stdout_path), stderr_path_(stderr_path) {
    pid_ = fork();
    if (pid_ == 0) {
      const int out = open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(out, STDOUT_FILENO);
      dup2(err, STDERR_FILENO);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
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

  void Signal(int sig) const { kill(pid_, sig); }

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

/// Run a command to completion and capture its stdout (test support; blocks).
inline std::pair<int, std::string> RunCapture(const std::vector<std::string>& argv, const std::string& scratch_prefix, double timeout_s) {
  ChildProcess p(argv, scratch_prefix + ".out", scratch_prefix + ".err");
  const auto rc = p.WaitFor(timeout_s);
  return {rc.value_or(-1), p.Stdout()};
}

/// A fresh scratch directory under /tmp.
inline std::string MakeScratchDir(const std::string& tag) {
  std::string templ = "/tmp/rotorlab-" + tag + "-XXXXXX";
  return mkdtemp(templ.data());
}

/// Copy a text file, replacing each `from` with `to` (a test's own rig name and DDS domain).
inline std::string WriteVariant(const std::string& src, const std::string& dst, const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = ChildProcess::ReadFile(src);
  for (const auto& [from, to] : edits) {
    const auto pos = text.find(from);
    if (pos == std::string::npos) throw std::runtime_error("WriteVariant: '" + from + "' not found in " + src);
    text.replace(pos, from.size(), to);
  }
  std::ofstream(dst) << text;
  return dst;
}

}  // namespace rotorlab::testing
