#include "rotorlab/daemon/service.hpp"

#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

namespace rotorlab::daemon {

ServiceNotifier::ServiceNotifier() {
  uint64_t usec = 0;
  // > 0: systemd (or a harness) wants pings every WATCHDOG_USEC; 0 keeps the environment.
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_usec_ = usec;
}

void ServiceNotifier::Send(const std::string& message) {
  const int rc = sd_notify(0, message.c_str());
  if (rc < 0) spdlog::warn("sd_notify failed: {}", rc);
}

void ServiceNotifier::Ready(const std::string& status) {
  Send(ready_ ? "STATUS=" + status : "READY=1\nSTATUS=" + status);
  ready_ = true;
}

void ServiceNotifier::Status(const std::string& status) { Send("STATUS=" + status); }

void ServiceNotifier::Watchdog() { Send("WATCHDOG=1"); }

void ServiceNotifier::Stopping(const std::string& status) { Send("STOPPING=1\nSTATUS=" + status); }

}  // namespace rotorlab::daemon
