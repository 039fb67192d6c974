#pragma once
// The daemon's commands (docs/cli.md), carried out off the RT thread: each verb's handler
// validates, preflights ([swap] preflight), loads and configures candidates, prepares parameter blocks, hands the RT thread one
// request through the mailbox and waits for its answer. It keeps each controller's parameter
// history, drains the RT thread's events (destroying what it retired, reporting rollbacks and
// faults) and knows the latched fault as Status and replies show it.
//
// Not realtime-safe. Submit is thread-safe (serialised); DrainEvents is the command thread's (and
// Submit's); the status accessors are any thread's.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/controller_names.hpp"
#include "rotorlab/daemon/controller_store.hpp"
#include "rotorlab/daemon/event_log.hpp"
#include "rotorlab/daemon/latest_state.hpp"
#include "rotorlab/daemon/excitation_schedule.hpp"
#include "rotorlab/daemon/rt_messages.hpp"
#include "rotorlab/daemon/swap_preflight.hpp"
#include "rotorlab/daemon/telemetry.hpp"
#include "rotorlab/protocol/command.hpp"

namespace rotorlab::daemon {

/// The latched fault as the command side knows it (from the RT thread's kFault event; cleared by a
/// successful reset), and how many faults were latched since start.
struct FaultView {
  FaultRecord latched;
  uint64_t total = 0;
};

class CommandService {
 public:
  /// `stopping`: the daemon is stopping (a wait for the RT thread gives up).
  CommandService(const config::Deployment& deployment, ControllerStore& store, ControllerNames& names, RtMailbox& mailbox, RtEventQueue& events,
                 EventLog& log, const LoopStats& stats, const std::atomic<bool>& stopping, const LatestState& latest);

  /// Validate and carry out one command; blocks until the RT thread applied it (or refused it, or
  /// 1 s plus any shadow phase passed).
  protocol::CommandOutcome Submit(const protocol::CommandRequest& request);
  /// SIGHUP: re-read the deployment and apply every controller's changed [controllers.NAME.params]
  /// as a live parameter change; anything else needs a restart (reported as events).
  void ReloadParameters();
  /// Destroy what the RT thread retired, release parameter blocks, report its events.
  void DrainEvents();

  /// The stop verb was received.
  [[nodiscard]] bool stop_requested() const noexcept { return stop_requested_.load(); }
  /// Any thread: for Status.
  [[nodiscard]] uint64_t param_version() const noexcept { return param_version_.load(); }
  [[nodiscard]] Fault last_rollback_reason() const noexcept { return static_cast<Fault>(last_rollback_reason_.load()); }
  [[nodiscard]] FaultView fault_view() const;

 private:
  using Outcome = protocol::CommandOutcome;
  using Request = protocol::CommandRequest;
  Outcome PostAndWait(const RtRequest& request, double extra_wait_s, RtReply* reply);
  Outcome TimingReset(const Request& req);
  Outcome Reset(const Request& req);
  Outcome Stop(const Request& req);
  Outcome Reference(const Request& req);
  Outcome SwapOrShadow(const Request& req);
  /// A candidate's check before it is loaded ([swap] preflight), logged. @throws std::runtime_error (no plugin file).
  PreflightVerdict Preflight(const config::ControllerConfig& cfg);
  Outcome Params(const Request& req);
  Outcome Excite(const Request& req);

  const config::Deployment& config_;
  ControllerStore& store_;
  ControllerNames& names_;
  RtMailbox& mailbox_;
  RtEventQueue& events_;
  EventLog& log_;
  const LoopStats& stats_;
  const std::atomic<bool>& stopping_;
  const LatestState& latest_;
  std::string deployment_path_;  // absolute: the preflight process reads the file
  std::mutex submit_mutex_;  // serialises Submit; never touched by the RT thread
  std::atomic<bool> stop_requested_{false};
  std::atomic<uint64_t> param_version_{1};
  std::atomic<uint8_t> last_rollback_reason_{0};
  mutable std::mutex fault_mutex_;
  FaultView fault_;
  uint64_t events_dropped_reported_ = 0;
  std::vector<std::string> input_names_;  // the plant's, for the excite command's channels
  // The last excite command's schedule, which the RT thread runs; replaced only after the RT thread
  // has moved to the next one, so never freed while it may read it.
  std::unique_ptr<ExcitationSchedule> excitation_;
};

}  // namespace rotorlab::daemon
