#pragma once
// rotorlabd's executive (docs/architecture.md): it only wires the units below and runs their
// threads.
//   RT thread         ControlLoop over the sensor source and command sink, with the SwapEngine
//                     and the SafetySupervisor
//   command thread    CommandListener → CommandService (verbs, parameter history, audit) and
//                     the drain of the RT thread's events (ControllerStore destroys what retired)
//   telemetry thread  TelemetryPublisher (State, Status, safety transitions)
//   main thread       ServiceSupervisor (sd_notify, watchdogs, SIGHUP)
//
// Construction, Run and Submit are not realtime-safe.

#include <atomic>
#include <memory>
#include <string>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/command_listener.hpp"
#include "rotorlab/daemon/command_service.hpp"
#include "rotorlab/daemon/control_loop.hpp"
#include "rotorlab/daemon/controller_names.hpp"
#include "rotorlab/daemon/controller_store.hpp"
#include "rotorlab/daemon/event_log.hpp"
#include "rotorlab/daemon/loop_ports.hpp"
#include "rotorlab/daemon/latest_state.hpp"
#include "rotorlab/daemon/request_port.hpp"
#include "rotorlab/daemon/rt_messages.hpp"
#include "rotorlab/daemon/safety_supervisor.hpp"
#include "rotorlab/daemon/swap_engine.hpp"
#include "rotorlab/daemon/telemetry.hpp"
#include "rotorlab/daemon/telemetry_publisher.hpp"
#include "rotorlab/ipc/dds.hpp"
#include "rotorlab/plants/plant.hpp"
#include "rotorlab/rt/rt_setup.hpp"

namespace rotorlab::daemon {

/// The units' settings from the deployment, as the Executive (and the in-process engine,
/// engine/inproc_run.hpp) builds them. Not realtime-safe.
SafetyLimits SafetyLimitsOf(const config::Deployment& d, uint32_t n_y);
SwapLimits SwapLimitsOf(const config::Deployment& d);
LoopSettings LoopSettingsOf(const config::Deployment& d);

struct ExecutiveOptions {
  std::string plugin_dir;   ///< overrides the config; empty = config or default
  int dds_domain = -1;      ///< overrides the config; −1 = config
  double duration_s = 0.0;  ///< stop by itself after this long; 0 = until signalled
};

class Executive {
 public:
  /// Loads the active plugin, connects to RouDi and DDS. @throws std::runtime_error / ConfigError.
  Executive(config::Deployment deployment, ExecutiveOptions options);
  ~Executive();

  /// Run until SIGINT/SIGTERM, a stop command or the duration. Returns the process exit code.
  int Run();

  /// Thread-safe (serialised): carry out one command as if it came over DDS.
  protocol::CommandOutcome Submit(const protocol::CommandRequest& request) { return service_->Submit(request); }

  /// Counters and histograms; read by tests running the executive in-process.
  [[nodiscard]] const LoopStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const LoopTiming& timing() const noexcept { return timing_; }
  /// Name of the active controller (any thread).
  [[nodiscard]] std::string active_controller() const { return names_.active(); }
  /// The STATUS= line for systemd: rig, active controller, cycle, safety state.
  [[nodiscard]] std::string ServiceStatus() const;

  /// The RT thread's name (pthread_setname_np), at most 15 characters.
  static constexpr const char* kRtThreadName = "rotorlab-rt";

 private:
  void RtThreadMain();

  config::Deployment config_;
  ExecutiveOptions options_;
  std::unique_ptr<plants::Plant> plant_;
  host::RigShape rig_;
  double safe_u_[ipc::kMaxChannels] = {};
  double reference_[ipc::kMaxChannels] = {};

  // The state the threads share; every unit below holds references into it.
  LoopStats stats_;
  LoopTiming timing_;
  TelemetryRing ring_;
  RtMailbox mailbox_;
  RtEventQueue events_;
  ControllerNames names_;
  LatestState latest_;
  SafetySupervisor supervisor_{SafetyLimits{}};
  std::atomic<bool> stop_{false};

  std::unique_ptr<ControllerStore> store_;
  std::unique_ptr<RequestPort> requests_;
  std::unique_ptr<ExcitationSchedule> excitation_;
  std::unique_ptr<SwapEngine> engine_;
  std::unique_ptr<IoxSensorSource> sensor_;
  std::unique_ptr<IoxCommandSink> commands_;
  std::unique_ptr<ControlLoop> loop_;
  std::unique_ptr<ipc::DdsParticipant> dds_;
  std::unique_ptr<ipc::DdsWriter> event_writer_;
  std::unique_ptr<EventLog> event_log_;
  std::unique_ptr<CommandService> service_;
  std::unique_ptr<CommandListener> listener_;
  std::unique_ptr<TelemetryPublisher> telemetry_;

  // The RT thread's setup, reported to Run once it is known.
  std::atomic<int> rt_setup_state_{0};  // 0 pending, 1 ok, −1 refused and not allowed
  rt::RtRequest rt_request_;
  rt::RtReport rt_report_;
  int64_t start_ns_ = 0;
};

}  // namespace rotorlab::daemon
