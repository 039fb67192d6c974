#pragma once
// The RT cycle (docs/architecture.md, design rule: no allocation, no locks, no logging, system
// calls only for the deadline sleep and the iceoryx take/publish). Every cycle:
//   1. the clock starts it (loop_clock.hpp); the newest sensor sample is taken
//   2. a request due at this boundary is applied (reference, timing reset here; controller
//      requests by the SwapEngine)
//   3. the SafetySupervisor judges the measurement (age, finiteness, envelope, rate)
//   4. the SwapEngine runs the controllers, or the rig gets its safe output; a running controller's
//      output gets the [[excitation]] due this cycle (excitation_schedule.hpp)
//   5. the actuator limits, the command published, a telemetry record pushed, the counters
// When stopping, the safe output is published marked final.
//
// Construction is not realtime-safe; Run is the RT thread's body.

#include <atomic>
#include <cstdint>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/excitation_schedule.hpp"
#include "rotorlab/daemon/loop_ports.hpp"
#include "rotorlab/daemon/reference_ramp.hpp"
#include "rotorlab/daemon/request_port.hpp"
#include "rotorlab/daemon/safety_supervisor.hpp"
#include "rotorlab/daemon/swap_engine.hpp"
#include "rotorlab/daemon/telemetry.hpp"

namespace rotorlab::daemon {

struct LoopSettings {
  config::Timing timing = config::Timing::kTimer;
  double rate_hz = 1000.0;
  int64_t sensor_timeout_ns = 50'000'000;  ///< no fresh sample for this long: stale
  bool lossless_telemetry = false;         ///< lockstep: wait for the telemetry ring instead of dropping
};

/// What the loop shares with the other threads: its records, counters and histograms.
struct LoopOutputs {
  TelemetryRing& ring;
  LoopStats& stats;
  LoopTiming& timing;
};

class ControlLoop {
 public:
  /// `safe_u`: the rig's safe input (n_u values); `reference`: the initial setpoint (n_r values).
  ControlLoop(const host::RigShape& rig, LoopSettings settings, SensorSource& sensor, CommandSink& commands, SafetySupervisor& supervisor,
              SwapEngine& engine, RequestPort& requests, ExcitationSchedule& excitation, RtEventQueue& events, LoopOutputs outputs,
              const double* safe_u, const double* reference);

  /// RT. Run cycles until `stop`; times are relative to `start_ns` (CLOCK_MONOTONIC).
  void Run(int64_t start_ns, const std::atomic<bool>& stop) noexcept;

 private:
  template <typename Clock>
  void RunWith(Clock& clock, int64_t period_ns, int64_t start_ns, const std::atomic<bool>& stop) noexcept;
  void Serve(uint64_t cycle) noexcept;
  void Publish(const double* u, uint64_t for_sample_seq, uint32_t flags) noexcept;

  host::RigShape rig_;
  LoopSettings settings_;
  SensorSource& sensor_;
  CommandSink& commands_;
  SafetySupervisor& supervisor_;
  SwapEngine& engine_;
  RequestPort& requests_;
  ExcitationSchedule* excitation_;  // the deployment's, or the last excite command's (owned by the command side)
  uint64_t excitation_base_ = 0;     // the cycle before its first: its cycle 1 is excitation_base_ + 1
  RtEventQueue& events_;
  LoopOutputs out_;
  double safe_u_[ipc::kMaxChannels] = {};
  double last_u_[ipc::kMaxChannels] = {};
  ReferenceRamp reference_;
  bool sensor_fresh_ = false;   // the sensor was fresh in the last cycle (for reset)
  uint64_t faults_reported_ = 0;
  uint64_t command_seq_ = 0;
};

}  // namespace rotorlab::daemon
