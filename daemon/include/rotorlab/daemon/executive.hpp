#pragma once
// rotorlabd's periodic executive (design.md §1): one RT thread per rig that, every period, waits
// for the absolute deadline, takes the newest sensor sample, checks its freshness, runs the
// active controller, applies the actuator limits and a NaN guard, publishes the command and pushes
// a telemetry record. A non-RT telemetry thread publishes State/Status over DDS.
//
// Construction and Run() are not realtime-safe; RtLoop() is the RT thread body and obeys
// design.md §5 (no allocation, no locks, no logging, syscalls only for the deadline sleep and
// the iceoryx take/publish).

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/plugin_host.hpp"
#include "rotorlab/daemon/telemetry.hpp"
#include "rotorlab/ipc/dds.hpp"
#include "rotorlab/ipc/iox_channels.hpp"
#include "rotorlab/plants/plant.hpp"
#include "rotorlab/rt/mailbox.hpp"
#include "rotorlab/rt/rt_setup.hpp"

namespace rotorlab::daemon {

struct ExecutiveOptions {
  std::string plugin_dir;   ///< overrides the config; empty = config or default
  int dds_domain = -1;      ///< overrides the config; −1 = config
  double duration_s = 0.0;  ///< stop by itself after this long; 0 = until signalled
};

class Executive {
 public:
  /// Loads the plugin, connects to RouDi and DDS. @throws std::runtime_error / ConfigError.
  Executive(config::Deployment deployment, ExecutiveOptions options);
  ~Executive();

  /// Run until SIGINT/SIGTERM (or duration). Returns the process exit code.
  int Run();

  /// Counters and histograms; read by tests running the executive in-process.
  [[nodiscard]] const LoopStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const LoopTiming& timing() const noexcept { return timing_; }

  /// The RT thread's name (pthread_setname_np), at most 15 characters.
  static constexpr const char* kRtThreadName = "rotorlab-rt";

 private:
  /// What the command thread asks of the RT thread, applied at a cycle boundary.
  struct RtRequestMessage {
    enum Kind : uint32_t { kTimingReset } kind;
  };
  struct RtReplyMessage {
    uint64_t effective_cycle;
    int32_t result;
  };

  void RtThreadMain();
  void RtLoop() noexcept;
  void TelemetryThreadMain();
  void CommandThreadMain();
  /// RT. Apply a pending request from the command thread, at the start of `cycle`.
  void ServeMailbox(uint64_t cycle) noexcept;
  /// RT. One ActuatorCommand with the next sequence number.
  void PublishCommand(const double* u, uint64_t for_sample_seq, uint32_t flags) noexcept;

  config::Deployment config_;
  ExecutiveOptions options_;
  std::unique_ptr<plants::Plant> plant_;
  RigShape rig_;
  std::unique_ptr<PluginLibrary> library_;
  std::unique_ptr<ControllerInstance> controller_;
  std::unique_ptr<ipc::IoxSubscriber<ipc::SensorSample>> sensor_sub_;
  std::unique_ptr<ipc::IoxPublisher<ipc::ActuatorCommand>> command_pub_;
  std::unique_ptr<ipc::DdsParticipant> dds_;
  std::unique_ptr<ipc::DdsWriter> state_writer_;
  std::unique_ptr<ipc::DdsWriter> status_writer_;
  std::unique_ptr<ipc::DdsReader> command_reader_;
  std::unique_ptr<ipc::DdsWriter> reply_writer_;

  TelemetryRing ring_;
  LoopStats stats_;
  LoopTiming timing_;
  rt::Mailbox<RtRequestMessage, RtReplyMessage> mailbox_;
  std::atomic<bool> stop_{false};
  std::atomic<int> rt_setup_state_{0};  // 0 pending, 1 ok, −1 refused and not allowed
  rt::RtRequest rt_request_;
  rt::RtReport rt_report_;
  std::string rt_summary_;  // rt_report_.Summary(), fixed once the RT thread is set up
  int64_t start_ns_ = 0;

  // RT-thread state, sized at configuration.
  double reference_[ipc::kMaxChannels] = {};
  double last_u_[ipc::kMaxChannels] = {};
  double safe_u_[ipc::kMaxChannels] = {};
  uint64_t command_seq_ = 0;
};

}  // namespace rotorlab::daemon
