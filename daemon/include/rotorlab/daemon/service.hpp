#pragma once
// rotorlabd as a systemd service (issue 8): the notification protocol of sd_notify(3) — READY=1,
// STATUS=…, WATCHDOG=1, STOPPING=1 — through libsystemd. Every call is a no-op when the daemon was
// not started with NOTIFY_SOCKET (a terminal, a test without the harness). Not realtime-safe: the
// executive's supervisor (its main thread) calls it, never the RT thread.

#include <cstdint>
#include <string>

namespace rotorlab::daemon {

class ServiceNotifier {
 public:
  ServiceNotifier();

  /// READY=1 with a status line; once (later calls only update the status).
  void Ready(const std::string& status);
  void Status(const std::string& status);
  void Watchdog();
  void Stopping(const std::string& status);

  [[nodiscard]] bool ready_sent() const noexcept { return ready_; }
  /// The watchdog interval systemd asked for (WATCHDOG_USEC), 0 if none.
  [[nodiscard]] uint64_t watchdog_usec() const noexcept { return watchdog_usec_; }

 private:
  void Send(const std::string& message);
  bool ready_ = false;
  uint64_t watchdog_usec_ = 0;
};

}  // namespace rotorlab::daemon
