#pragma once
// rotorlabd's periodic executive (design.md §1, §3, §5): one RT thread per rig that, every cycle,
// serves the command mailbox, takes the newest sensor sample, checks its freshness, runs the
// active controller (and a shadow candidate, if any), applies the safety checks and actuator
// limits, publishes the command and pushes a telemetry record. Around it, non-RT threads: the
// telemetry thread (State/Status over DDS) and the command thread (Command/CommandReply over DDS,
// plugin loading, hot swap preparation, destruction of retired controllers).
//
// Hot swap (issue 5): a candidate is created and configured off the RT thread, optionally run in
// shadow for N cycles on live inputs, then committed at a cycle boundary with a bumpless seed
// (current y, r and last u). The previous controller stays loaded for a rollback window and is
// restored automatically, in the same cycle, if the new one gives non-finite output, fails,
// exceeds its time budget or drives the outputs out of the rig's envelope. Live parameters work
// the same way: a block prepared off the RT thread, exchanged in at a boundary, rolled back the
// same way. Retired controllers and parameter blocks go back to the command thread through a
// lock-free ring and are destroyed and unloaded there.
//
// Construction, Run() and Submit() are not realtime-safe; RtLoop() is the RT thread body and obeys
// design.md §5 (no allocation, no locks, no logging, syscalls only for the deadline sleep and the
// iceoryx take/publish).

#include <array>
#include <cstdio>
#include <map>
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/command_codes.hpp"
#include "rotorlab/daemon/command_validation.hpp"
#include "rotorlab/daemon/event_log.hpp"
#include "rotorlab/daemon/local_commands.hpp"
#include "rotorlab/daemon/safety_supervisor.hpp"
#include "rotorlab/daemon/plugin_host.hpp"
#include "rotorlab/daemon/telemetry.hpp"
#include "rotorlab/ipc/dds.hpp"
#include "rotorlab/ipc/iox_channels.hpp"
#include "rotorlab/plants/plant.hpp"
#include "rotorlab/rt/mailbox.hpp"
#include "rotorlab/rt/rt_setup.hpp"
#include "rotorlab/rt/spsc_ring.hpp"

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

  /// Non-RT, thread-safe (serialised). Validate and carry out one command; blocks until the RT
  /// thread applied it (or refused it, or 1 s plus any shadow phase passed).
  CommandOutcome Submit(const CommandRequest& request);

  /// Counters and histograms; read by tests running the executive in-process.
  [[nodiscard]] const LoopStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const LoopTiming& timing() const noexcept { return timing_; }
  /// Name of the active controller (non-RT; for tests and Status).
  [[nodiscard]] std::string active_controller() const;

  /// The STATUS= line for systemd: rig, active controller, cycle, safety state (non-RT).
  [[nodiscard]] std::string ServiceStatus() const;

  /// The RT thread's name (pthread_setname_np), at most 15 characters.
  static constexpr const char* kRtThreadName = "rotorlab-rt";

 private:
  // Why the RT thread rolled a controller back, refused a candidate or latched a fault: the
  // supervisor's Fault (FaultName gives Status `fault`, replies and logs their words).
  struct RtRequestMessage {
    enum Kind : uint32_t { kTimingReset, kSwap, kShadow, kReference, kParams, kReset } kind;
    ControllerInstance* candidate;
    uint32_t candidate_slot;
    uint64_t shadow_cycles;
    rl_param_block* block;
    double values[ipc::kMaxChannels];
    uint32_t n_values;
    double ramp_s;
  };
  struct RtReplyMessage {
    uint64_t effective_cycle;
    CommandResult result;
    Fault reason;
    Fault persists{};  // reset refused: what still holds
    uint64_t shadow_cycles;
    double max_abs_diff[ipc::kMaxChannels];
    double rms_diff[ipc::kMaxChannels];
  };
  /// RT → command thread: things to destroy or report, in order.
  struct RtEvent {
    enum Kind : uint8_t { kRetire, kReleaseBlock, kRolledBack, kParamsRolledBack, kFault, kScheduled } kind;
    uint64_t cycle;
    Fault reason;
    ControllerInstance* instance;
    rl_param_block* block;
    FaultRecord fault{};  // kFault: what the supervisor latched
  };

  /// A [[schedule]] entry, prepared at construction (swap candidates included) and applied by the
  /// RT thread at its cycle like a mailbox request, without anyone waiting for the reply.
  struct ScheduledRequest {
    uint64_t cycle;
    RtRequestMessage request;
  };

  /// Non-RT (the supervisor, on SIGHUP): re-read the deployment and apply every controller's
  /// changed [controllers.NAME.params] as a live parameter change; anything else needs a restart.
  void ReloadParameters();
  /// Non-RT (command thread). The event (and log line) of a command carried out or refused, and
  /// its line in the audit file.
  void RecordCommand(const std::string& who, const CommandRequest& request, const CommandOutcome& outcome);

  void RtThreadMain();
  /// Construction. Turn config_.schedule into schedule_.
  void PrepareSchedule();
  /// RT. Answer the request in progress: to the mailbox, or as an event for a scheduled one.
  void Answer(uint64_t cycle) noexcept;
  void RtLoop() noexcept;
  void TelemetryThreadMain();
  void CommandThreadMain();
  /// RT. Take a pending request from the command thread at the start of `cycle`.
  void ServeMailbox(uint64_t cycle) noexcept;
  /// RT. One ActuatorCommand with the next sequence number.
  void PublishCommand(const double* u, uint64_t for_sample_seq, uint32_t flags) noexcept;
  /// RT. Run the controllers for one cycle; false if the output must be the safe output.
  bool ControlStep(uint64_t cycle, const rl_update_in& in, double* u) noexcept;
  /// RT. Accept what the last swap or parameter change committed: retire the warm previous
  /// controller and release the previous parameters.
  void CloseWindows(uint64_t cycle) noexcept;
  /// RT. Is this output (and this cycle's measurement, judged by the supervisor) acceptable?
  /// Sets *reason if not.
  bool OutputHealthy(rl_status status, const double* u, int64_t took_ns, Fault* reason) const noexcept;
  /// RT. Call into `c` (its update or activate) under the crash guard, visible to the hang
  /// watchdog from `start_ns` (the caller's clock reading: no second one per call). A crash or an
  /// interrupted hang quarantines `c`, sets guard_failure_ and returns RL_ERR_INTERNAL.
  template <typename F>
  rl_status GuardedCall(ControllerInstance* c, int64_t start_ns, F&& call) noexcept;
  /// RT. Make the pending candidate active in this cycle (with a rollback window, unless the
  /// controller it replaces is quarantined).
  void CommitCandidate(uint64_t cycle) noexcept;
  /// RT. Latch the fault behind a controller failure outside any rollback window.
  void LatchControllerFault(uint64_t cycle, Fault reason, rl_status status, const double* u, int64_t took_ns) noexcept;
  /// RT. Hand something to the command thread (retried next cycle if the ring is full).
  void PostEvent(const RtEvent& event) noexcept;
  void FlushEvents() noexcept;
  /// Non-RT (command thread). Destroy retired instances, release blocks, log.
  void DrainEvents();
  CommandOutcome PostAndWait(const RtRequestMessage& request, double extra_wait_s, RtReplyMessage* reply);
  uint32_t AssignSlot(const std::string& name);
  /// Non-RT. Load (a rebuilt file is a new library), create and configure an instance of `cfg`
  /// with its newest parameters; the command thread owns it. @throws what the plugin host throws.
  ControllerInstance* NewInstance(const config::ControllerConfig& cfg);
  void PublishState(const TelemetryRecord& rec);

  config::Deployment config_;
  ExecutiveOptions options_;
  std::unique_ptr<plants::Plant> plant_;
  RigShape rig_;
  std::unique_ptr<PluginLoader> loader_;
  std::vector<std::unique_ptr<ControllerInstance>> instances_;  // owned by the command thread
  std::map<std::string, std::vector<std::vector<Setting>>> param_history_;  // per controller, newest last
  std::unique_ptr<ipc::IoxSubscriber<ipc::SensorSample>> sensor_sub_;
  std::unique_ptr<ipc::IoxPublisher<ipc::ActuatorCommand>> command_pub_;
  std::unique_ptr<ipc::DdsParticipant> dds_;
  std::unique_ptr<ipc::DdsWriter> state_writer_;
  std::unique_ptr<ipc::DdsWriter> status_writer_;
  static constexpr std::array<const char*, 3> kCommandTopics = {ipc::kCommandTopic, ipc::kSupervisorCommandTopic, ipc::kStopCommandTopic};
  std::array<std::unique_ptr<ipc::DdsReader>, 3> command_readers_;  // one per kCommandTopics; none with commands.dds = false
  std::unique_ptr<ipc::DdsWaitSet> command_wait_;                   // wakes on any of them
  std::unique_ptr<LocalCommandSocket> local_commands_;             // commands.local_socket
  std::FILE* audit_ = nullptr;                                     // log.audit, JSON lines
  std::unique_ptr<ipc::DdsWriter> reply_writer_;
  std::unique_ptr<ipc::DdsWriter> event_writer_;
  std::unique_ptr<EventLog> event_log_;
  struct SignalLabels {
    std::string outputs, inputs;  // "az[rad],el[rad]" for Status
    std::string controllers;      // "pid,lqg"
  } signal_labels_;

  TelemetryRing ring_;
  LoopStats stats_;
  LoopTiming timing_;
  rt::Mailbox<RtRequestMessage, RtReplyMessage> mailbox_;
  rt::SpscRing<RtEvent, 64> events_;
  ReplayGuard replay_guard_{10.0};  // reconfigured from commands.max_age_s; the command thread's
  std::mutex submit_mutex_;  // serialises Submit (command thread, tests); never touched by the RT thread
  std::atomic<bool> stop_{false};
  std::atomic<bool> stop_requested_{false};  // the stop command
  std::atomic<int> rt_setup_state_{0};  // 0 pending, 1 ok, −1 refused and not allowed
  rt::RtRequest rt_request_;
  rt::RtReport rt_report_;
  std::string rt_summary_;  // rt_report_.Summary(), fixed once the RT thread is set up
  int64_t start_ns_ = 0;

  // Controller names by slot, written by the command thread before the RT thread sees the slot,
  // read by the telemetry thread; a slot is reused only 64 controllers later.
  static constexpr uint32_t kSlots = 64;
  static constexpr uint32_t kNoSlot = UINT32_MAX;
  std::array<std::array<char, 48>, kSlots> names_{};
  uint32_t next_slot_ = 0;
  std::atomic<uint32_t> active_slot_{0};
  std::atomic<uint32_t> candidate_slot_{kNoSlot};
  std::atomic<uint64_t> param_version_{0};
  std::atomic<uint8_t> last_reason_{0};
  // The latched fault as the non-RT side knows it (from the RT thread's kFault event; cleared by
  // a successful reset), for Status and replies.
  mutable std::mutex fault_mutex_;
  FaultRecord latched_view_;
  uint64_t faults_total_ = 0;

  // RT-thread state, sized at configuration.
  ControllerInstance* active_ = nullptr;
  ControllerInstance* candidate_ = nullptr;  // shadow, then committed
  ControllerInstance* previous_ = nullptr;   // warm during the rollback window
  uint32_t active_slot_rt_ = 0, candidate_slot_rt_ = kNoSlot, previous_slot_rt_ = kNoSlot;
  bool activated_ = false;
  SafetySupervisor supervisor_{SafetyLimits{}};  // configured in the constructor
  uint64_t faults_reported_ = 0;                // latched faults already posted as events
  bool have_fresh_now_ = false;                 // the sensor is fresh this cycle (for reset)
  int64_t last_took_ns_ = 0;                    // the active controller's last update() time
  Fault guard_failure_ = Fault::kNone;        // the last GuardedCall's crash or hang
  int guard_signal_ = 0;                        // and its signal
  // The hang watchdog's view (supervisor thread): when the guarded call in progress began (0:
  // none) and a count of calls, so that it never interrupts a call that began after it looked.
  std::atomic<int64_t> plugin_call_since_ns_{0};
  std::atomic<uint64_t> plugin_calls_{0};
  rl_status last_status_ = RL_OK;
  bool pending_commit_ = false;
  bool reply_pending_ = false;  // a request is in progress over several cycles (shadow)
  RtRequestMessage current_{};
  bool current_scheduled_ = false;           // current_ came from schedule_
  std::vector<ScheduledRequest> schedule_;   // sorted by cycle; sized before the RT thread starts
  size_t next_scheduled_ = 0;
  RtReplyMessage reply_{};
  uint64_t shadow_remaining_ = 0;
  bool commit_after_shadow_ = false;
  double shadow_sum_sq_[ipc::kMaxChannels] = {};
  uint64_t rollback_until_cycle_ = 0;
  rl_param_block* rollback_block_ = nullptr;  // the previous parameters, during the params window
  uint64_t params_rollback_until_cycle_ = 0;
  int64_t budget_ns_ = 0;
  uint64_t window_cycles_ = 0;
  double reference_[ipc::kMaxChannels] = {};
  double ramp_from_[ipc::kMaxChannels] = {};
  double ramp_to_[ipc::kMaxChannels] = {};
  uint64_t ramp_start_cycle_ = 0, ramp_cycles_ = 0;
  double last_u_[ipc::kMaxChannels] = {};
  double safe_u_[ipc::kMaxChannels] = {};
  std::array<RtEvent, 16> unsent_{};
  size_t n_unsent_ = 0;
  std::atomic<uint64_t> rt_events_dropped_{0};  ///< RT events lost with the queue and its spill full (RT writes)
  uint64_t rt_events_dropped_reported_ = 0;     ///< command thread: how many of them it has reported
  uint64_t command_seq_ = 0;
};

}  // namespace rotorlab::daemon
