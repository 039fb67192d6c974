#pragma once
// The rig's last record as the telemetry thread took it from the RT thread's ring: where the rig
// is (outputs, reference, command), for the swap preflight on the command thread.
// Not realtime-safe (a mutex): neither of its threads is the RT thread.

#include <mutex>
#include <optional>

#include "rotorlab/daemon/telemetry.hpp"

namespace rotorlab::daemon {

class LatestState {
 public:
  /// The telemetry thread, once per batch it drains.
  void Set(const TelemetryRecord& record) {
    std::lock_guard lock(mutex_);
    record_ = record;
  }
  /// The last record with a fresh sensor sample, if there has been one.
  [[nodiscard]] std::optional<TelemetryRecord> Get() const {
    std::lock_guard lock(mutex_);
    return record_;
  }

 private:
  mutable std::mutex mutex_;
  std::optional<TelemetryRecord> record_;
};

}  // namespace rotorlab::daemon
