#pragma once
// What the RT loop runs on, built from a deployment once: the plant model (for the envelope, the
// safe input and the signal names), the rig's shape, the safety supervisor, the controller store
// with the active controller loaded, the request port with the schedule, the excitation, the swap
// engine, and the state they and the other threads share (counters, timing, the telemetry ring,
// the RT mailbox and event queue, the controller names).
//
// Two shells build on it: rotorlabd's Executive adds iceoryx ends, DDS and its threads; the
// in-process engine (engine/) adds a simulator as the loop's ends and drains the ring and events
// between cycles. One core, so that what the engine runs is what the daemon runs.
//
// Not realtime-safe: construction and MakeLoop happen before the RT thread starts; the accessors
// hand out references the units keep.

#include <memory>
#include <string>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/control_loop.hpp"
#include "rotorlab/daemon/controller_names.hpp"
#include "rotorlab/daemon/controller_store.hpp"
#include "rotorlab/daemon/excitation_schedule.hpp"
#include "rotorlab/daemon/loop_ports.hpp"
#include "rotorlab/daemon/request_port.hpp"
#include "rotorlab/daemon/rt_messages.hpp"
#include "rotorlab/daemon/safety_supervisor.hpp"
#include "rotorlab/daemon/swap_engine.hpp"
#include "rotorlab/daemon/telemetry.hpp"
#include "rotorlab/ipc/messages.hpp"
#include "rotorlab/plants/plant.hpp"

namespace rotorlab::daemon {

/// The units' settings from the deployment. Not realtime-safe.
SafetyLimits SafetyLimitsOf(const config::Deployment& d, uint32_t n_y);
SwapLimits SwapLimitsOf(const config::Deployment& d);
LoopSettings LoopSettingsOf(const config::Deployment& d);

class LoopCore {
 public:
  /// Resolves the envelope into the deployment (the plant's stops where it sets none), loads and
  /// configures the active controller from `plugin_dir` (empty: the deployment's, or the default).
  /// @throws std::runtime_error / config::ConfigError (a plugin that does not load, a bad schedule).
  LoopCore(config::Deployment deployment, const std::string& plugin_dir);
  LoopCore(const LoopCore&) = delete;
  LoopCore& operator=(const LoopCore&) = delete;

  /// The loop on these units and the given ends (which must outlive it).
  [[nodiscard]] std::unique_ptr<ControlLoop> MakeLoop(const LoopSettings& settings, SensorSource& sensor, CommandSink& commands);

  /// The deployment with its envelope resolved: what every unit was built from.
  [[nodiscard]] const config::Deployment& deployment() const noexcept { return deployment_; }
  [[nodiscard]] const plants::Plant& plant() const noexcept { return *plant_; }
  [[nodiscard]] const host::RigShape& rig() const noexcept { return rig_; }
  /// The controller active at start, as loaded (valid until a swap retires it).
  [[nodiscard]] const host::ControllerInstance& initial_controller() const noexcept { return *initial_; }

  // The state the threads share (each unit holds references into it).
  LoopStats& stats() noexcept { return stats_; }
  [[nodiscard]] const LoopStats& stats() const noexcept { return stats_; }
  LoopTiming& timing() noexcept { return timing_; }
  [[nodiscard]] const LoopTiming& timing() const noexcept { return timing_; }
  TelemetryRing& ring() noexcept { return *ring_; }
  RtMailbox& mailbox() noexcept { return mailbox_; }
  RtEventQueue& events() noexcept { return events_; }
  ControllerNames& names() noexcept { return names_; }
  [[nodiscard]] const ControllerNames& names() const noexcept { return names_; }
  ControllerStore& store() noexcept { return store_; }
  SwapEngine& engine() noexcept { return *engine_; }

 private:
  config::Deployment deployment_;
  std::unique_ptr<plants::Plant> plant_;
  host::RigShape rig_;
  double safe_u_[ipc::kMaxChannels] = {};
  double reference_[ipc::kMaxChannels] = {};  // the deployment's setpoint; zeros where it has none
  SafetySupervisor supervisor_;
  LoopStats stats_;
  LoopTiming timing_;
  std::unique_ptr<TelemetryRing> ring_;  // on the heap: its records are large
  RtMailbox mailbox_;
  RtEventQueue events_;
  ControllerNames names_;
  ControllerStore store_;
  host::ControllerInstance* initial_ = nullptr;
  std::unique_ptr<RequestPort> requests_;
  std::unique_ptr<ExcitationSchedule> excitation_;
  std::unique_ptr<SwapEngine> engine_;
};

}  // namespace rotorlab::daemon
