#pragma once
// A stand-in for systemd's end of sd_notify(3) in tests: an AF_UNIX datagram socket that a child
// started with NOTIFY_SOCKET=<path> sends READY=1, STATUS=…, WATCHDOG=1 and STOPPING=1 to. Test
// support (not realtime-safe).
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace rotorlab::testing {

class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.size() >= sizeof addr.sun_path) throw std::runtime_error("notify socket path too long");
    std::strcpy(addr.sun_path, path.c_str());
    unlink(path.c_str());
    if (fd_ < 0 || bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) throw std::runtime_error("cannot bind " + path);
  }
  ~NotifySocket() {
    if (fd_ >= 0) close(fd_);
    unlink(path_.c_str());
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  /// The environment entry for the child.
  [[nodiscard]] std::string Env() const { return "NOTIFY_SOCKET=" + path_; }

  /// Every datagram that arrives within `seconds`, one string each (lines separated by '\n').
  std::vector<std::string> Collect(double seconds) {
    std::vector<std::string> out;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) break;
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left)) <= 0) continue;
      char buf[4096];
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n > 0) out.emplace_back(buf, static_cast<size_t>(n));
    }
    return out;
  }
  /// Wait up to `seconds` for a datagram containing `needle`; all datagrams seen go to `seen`.
  bool WaitFor(const std::string& needle, double seconds, std::vector<std::string>* seen = nullptr) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      for (const auto& m : Collect(0.05)) {
        if (seen != nullptr) seen->push_back(m);
        if (m.find(needle) != std::string::npos) return true;
      }
    }
    return false;
  }

 private:
  std::string path_;
  int fd_ = -1;
};

inline size_t CountContaining(const std::vector<std::string>& messages, const std::string& needle) {
  size_t n = 0;
  for (const auto& m : messages) n += m.find(needle) != std::string::npos ? 1 : 0;
  return n;
}

}  // namespace rotorlab::testing
