#pragma once
// The telemetry thread (docs/monitoring.md): drains the RT thread's records, publishes State
// decimated (telemetry.state_decimation) and Status every telemetry.status_period_ms over DDS,
// reports safety transitions as events, at most 20 per 10 s, and keeps the latest record
// (LatestState) for the swap preflight.
//
// Not realtime-safe; Run is the telemetry thread's body.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/command_service.hpp"
#include "rotorlab/daemon/controller_names.hpp"
#include "rotorlab/daemon/event_log.hpp"
#include "rotorlab/daemon/latest_state.hpp"
#include "rotorlab/daemon/telemetry.hpp"
#include "rotorlab/ipc/dds.hpp"

namespace rotorlab::daemon {

/// What Status shows besides the loop's own counters, taken when it is published.
struct StatusSnapshot {
  uint64_t param_version = 0;
  Fault last_rollback_reason = Fault::kNone;  ///< Status `fault` (the wire name stays)
  FaultView faults;
  uint64_t events = 0;
  uint64_t events_dropped = 0;
};

/// Status's labels: "az[rad],el[rad]" for outputs and inputs, "pid,lqg" for the controllers.
struct SignalLabels {
  std::string outputs, inputs, controllers;
  std::string envelope;  ///< config::EnvelopeText
};

class TelemetryPublisher {
 public:
  /// Creates the State and Status writers. @throws std::runtime_error.
  TelemetryPublisher(const config::Deployment& deployment, SignalLabels labels, ipc::DdsParticipant& dds, TelemetryRing& ring, const LoopStats& stats,
                     const LoopTiming& timing, const ControllerNames& names, EventLog& log, std::function<StatusSnapshot()> snapshot,
                     LatestState& latest);

  /// Status `rt`: the RT thread's setup, known once it started (set before Run).
  void SetRtSummary(std::string summary) { rt_summary_ = std::move(summary); }
  /// Publish until `stop` and the RT thread stopped (stats.running false), then a last Status
  /// "stopped". Times are relative to `start_ns`.
  void Run(const std::atomic<bool>& stop, int64_t start_ns);

 private:
  void PublishStatus(const char* mode, int64_t start_ns);

  const config::Deployment& config_;
  SignalLabels labels_;
  TelemetryRing& ring_;
  const LoopStats& stats_;
  const LoopTiming& timing_;
  const ControllerNames& names_;
  EventLog& log_;
  std::function<StatusSnapshot()> snapshot_;
  LatestState& latest_;
  std::string rt_summary_;
  ipc::DdsWriter state_writer_;
  ipc::DdsWriter status_writer_;
};

}  // namespace rotorlab::daemon
