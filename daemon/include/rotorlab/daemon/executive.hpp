#pragma once
// rotorlabd's executive (docs/architecture.md): the loop's core (LoopCore: the units the RT
// loop runs on) with iceoryx ends, DDS and the daemon's threads around it.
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
#include "rotorlab/daemon/loop_core.hpp"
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
  [[nodiscard]] const LoopStats& stats() const noexcept { return core_.stats(); }
  [[nodiscard]] const LoopTiming& timing() const noexcept { return core_.timing(); }
  /// Name of the active controller (any thread).
  [[nodiscard]] std::string active_controller() const { return core_.names().active(); }
  /// The STATUS= line for systemd: rig, active controller, cycle, safety state.
  [[nodiscard]] std::string ServiceStatus() const;

  /// The RT thread's name (pthread_setname_np), at most 15 characters.
  static constexpr const char* kRtThreadName = "rotorlab-rt";

 private:
  void RtThreadMain();

  ExecutiveOptions options_;
  LoopCore core_;  // the controllers first: a plugin that does not load stops the daemon before it connects
  const config::Deployment& config_ = core_.deployment();
  LatestState latest_;
  std::atomic<bool> stop_{false};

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
