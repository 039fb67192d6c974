#include "rotorlab/daemon/executive.hpp"

#include <pthread.h>
#include <csignal>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <limits>

#include "rotorlab/common/signals.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/daemon/service.hpp"
#include "rotorlab/plants/deployment_plant.hpp"
#include "rotorlab/rt/crash_guard.hpp"
#include "rotorlab/rt/periodic_timer.hpp"

namespace rotorlab::daemon {

Executive::Executive(config::Deployment deployment, ExecutiveOptions options) : config_(std::move(deployment)), options_(std::move(options)) {
  plant_ = plants::MakeDeploymentPlant(config_);
  rig_ = RigShapeOf(config_, *plant_);
  auto join = [](const std::vector<std::string>& labels) {
    std::string out;
    for (const auto& l : labels) out += (out.empty() ? "" : ",") + l;
    return out;
  };
  std::vector<std::string> controller_names;
  for (const auto& c : config_.controllers) controller_names.push_back(c.name);
  signal_labels_ = {join(plants::OutputLabels(*plant_)), join(plants::InputLabels(*plant_)), join(controller_names)};
  plant_->SafeInput(std::span<double>(safe_u_, rig_.n_u));
  std::copy_n(safe_u_, rig_.n_u, last_u_);
  std::copy(config_.rig.reference.begin(), config_.rig.reference.end(), reference_);  // empty: zeros
  SafetyLimits limits;
  limits.n_y = rig_.n_y;
  for (uint32_t i = 0; i < rig_.n_y; ++i) {
    if (i < config_.rig.output_min.size()) limits.y_min[i] = config_.rig.output_min[i];
    if (i < config_.rig.output_max.size()) limits.y_max[i] = config_.rig.output_max[i];
    if (i < config_.rig.output_rate_max.size()) limits.rate_max[i] = config_.rig.output_rate_max[i];
  }
  limits.stale_gap_ns = static_cast<int64_t>(config_.executive.sensor_timeout_ms * 1e6);
  limits.stale_fault_ns = static_cast<int64_t>(config_.safety.stale_fault_ms * 1e6);
  limits.budget_strikes = static_cast<uint32_t>(config_.safety.budget_strikes);
  supervisor_ = SafetySupervisor(limits);
  replay_guard_ = ReplayGuard(config_.commands.max_age_s);
  budget_ns_ = static_cast<int64_t>(config_.executive.controller_budget_us * 1e3);
  window_cycles_ = static_cast<uint64_t>(std::llround(config_.executive.rollback_window_ms * 1e-3 * config_.executive.rate_hz));

  std::string plugin_dir = options_.plugin_dir;
  if (plugin_dir.empty()) plugin_dir = config_.executive.plugin_dir;
  if (plugin_dir.empty()) plugin_dir = DefaultPluginDir();
  loader_ = std::make_unique<PluginLoader>(plugin_dir);
  for (const auto& c : config_.controllers) param_history_[c.name].push_back(c.params);
  const config::ControllerConfig* active = config_.FindController(config_.rig.controller);
  auto library = loader_->Load(active->plugin);
  instances_.push_back(std::make_unique<ControllerInstance>(library, rig_, *active));
  active_ = instances_.back().get();
  active_slot_rt_ = AssignSlot(active->name);
  active_slot_.store(active_slot_rt_);
  param_version_.store(1);
  PrepareSchedule();
  spdlog::info("controller '{}' loaded from {} ({} {})", active->name, library->path(), library->table().name, library->table().version);

  ipc::InitIceoryxRuntime("rotorlabd", config_.rig.name);
  sensor_sub_ = std::make_unique<ipc::IoxSubscriber<ipc::SensorSample>>(config_.rig.name, "SensorSample");
  if (config_.executive.timing != "timer") sensor_sub_->EnableWaiting();
  command_pub_ = std::make_unique<ipc::IoxPublisher<ipc::ActuatorCommand>>(config_.rig.name, "ActuatorCommand");

  const int domain = options_.dds_domain >= 0 ? options_.dds_domain : config_.dds.domain;
  dds_ = std::make_unique<ipc::DdsParticipant>(domain, config_.dds.loopback, config_.dds.identity);
  state_writer_ = std::make_unique<ipc::DdsWriter>(*dds_, &rotorlab_msg_State_desc, ipc::kStateTopic,
                                                   config_.telemetry.lossless ? ipc::TopicQos::kStateLossless : ipc::TopicQos::kState);
  // Status is the rig's heartbeat: offered deadline twice its period (at most 1 s, see the
  // config's range), so that a monitor requesting ipc::kMonitorDeadlineS matches every rig.
  status_writer_ = std::make_unique<ipc::DdsWriter>(*dds_, &rotorlab_msg_Status_desc, ipc::kStatusTopic, ipc::TopicQos::kStatus,
                                                    ipc::QosExtras{2e-3 * config_.telemetry.status_period_ms});
  if (config_.commands.dds) {
    command_wait_ = std::make_unique<ipc::DdsWaitSet>(*dds_);
    for (size_t k = 0; k < kCommandTopics.size(); ++k) {
      command_readers_[k] = std::make_unique<ipc::DdsReader>(*dds_, &rotorlab_msg_Command_desc, kCommandTopics[k], ipc::TopicQos::kCommand);
      command_wait_->Attach(*command_readers_[k]);
    }
  }
  if (!config_.commands.local_socket.empty()) local_commands_ = std::make_unique<LocalCommandSocket>(config_.commands.local_socket);
  if (!config_.log.audit.empty()) {
    audit_ = std::fopen(config_.log.audit.c_str(), "a");
    if (audit_ == nullptr) throw std::runtime_error("log.audit " + config_.log.audit + ": " + std::strerror(errno));
  }
  reply_writer_ = std::make_unique<ipc::DdsWriter>(*dds_, &rotorlab_msg_CommandReply_desc, ipc::kCommandReplyTopic, ipc::TopicQos::kCommand);
  event_writer_ = std::make_unique<ipc::DdsWriter>(*dds_, &rotorlab_msg_Event_desc, ipc::kEventTopic, ipc::TopicQos::kEvent);
  event_log_ = std::make_unique<EventLog>(config_.rig.name, event_writer_.get());
  event_log_->Report(Severity::kInfo, "start", 0,
                     fmt::format("rig '{}': {} Hz, DDS domain {}{}, controller '{}' ({} {}), config {}", config_.rig.name, config_.executive.rate_hz,
                                 domain,
                                 std::string(config_.dds.loopback ? " (loopback)" : "") + (config_.dds.identity.empty() ? "" : ", DDS Security as " + config_.dds.identity) +
                                     (config_.commands.dds ? "" : ", no commands over DDS") +
                                     (config_.commands.local_socket.empty() ? "" : ", commands on " + config_.commands.local_socket),
                                 active->name, library->table().name, library->table().version,
                                 config_.hash));
}

Executive::~Executive() {
  if (audit_ != nullptr) std::fclose(audit_);
}

void Executive::PrepareSchedule() {
  for (const auto& action : config_.schedule) {
    ScheduledRequest s{};
    // The cycle whose time is t_s: cycle k runs at (k − 1) periods.
    s.cycle = static_cast<uint64_t>(std::llround(action.t_s * config_.executive.rate_hz)) + 1;
    if (action.kind == config::ScheduledAction::Kind::kReference) {
      s.request.kind = RtRequestMessage::kReference;
      s.request.n_values = static_cast<uint32_t>(std::min<size_t>(action.reference.size(), ipc::kMaxChannels));
      std::copy_n(action.reference.begin(), s.request.n_values, s.request.values);
      s.request.ramp_s = action.ramp_s;
    } else {
      // Each scheduled swap gets its own instance, configured now, off the RT thread.
      const config::ControllerConfig* cfg = config_.FindController(action.controller);
      s.request.kind = RtRequestMessage::kSwap;
      s.request.candidate = NewInstance(*cfg);
      s.request.candidate_slot = AssignSlot(cfg->name);
    }
    schedule_.push_back(s);
  }
  if (!schedule_.empty()) spdlog::info("schedule: {} timed actions, the first at cycle {}", schedule_.size(), schedule_.front().cycle);
}

uint32_t Executive::AssignSlot(const std::string& name) {
  const uint32_t slot = next_slot_++ % kSlots;
  auto& dst = names_[slot];
  const size_t len = std::min(name.size(), dst.size() - 1);
  std::memcpy(dst.data(), name.data(), len);
  dst[len] = '\0';
  return slot;
}

std::string Executive::ServiceStatus() const {
  const auto safety = static_cast<Safety>(stats_.safety.load());
  std::string line = "rig '" + config_.rig.name + "': controller '" + active_controller() + "', cycle " + std::to_string(stats_.cycle.load()) + ", ";
  line += safety == Safety::kOk ? "running" : std::string(SafetyName(safety)) + " (safe output)";
  return line;
}

ControllerInstance* Executive::NewInstance(const config::ControllerConfig& cfg) {
  instances_.push_back(std::make_unique<ControllerInstance>(loader_->Load(cfg.plugin), rig_, cfg, &param_history_[cfg.name].back()));
  return instances_.back().get();
}

std::string Executive::active_controller() const { return names_[active_slot_.load(std::memory_order_acquire)].data(); }

int Executive::Run() {
  start_ns_ = MonotonicNowNs();
  event_log_->SetStart(start_ns_);
  // SIGINT, SIGTERM and SIGHUP go to this thread only: the workers start with them blocked, so no
  // handler ever interrupts the RT thread's sleep or wait.
  sigset_t handled, previous;
  sigemptyset(&handled);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&handled, sig);
  pthread_sigmask(SIG_BLOCK, &handled, &previous);
  rt::InstallCrashGuard();  // a crashing or hanging controller is caught on the RT thread
  std::thread rt_thread([this] { RtThreadMain(); });
  while (rt_setup_state_.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  spdlog::info("RT thread: {}", rt_summary_);
  if (rt_setup_state_.load() < 0) {
    for (const auto& refusal : rt_report_.Refusals(rt_request_)) spdlog::critical("real-time setup: {}", refusal);
    spdlog::critical("refusing to run without the real-time setup (rt.allow_non_rt = false in {})", config_.path);
    pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    rt_thread.join();
    return 3;
  }
  for (const auto& refusal : rt_report_.Refusals(rt_request_)) spdlog::warn("real-time setup: {} (allowed by rt.allow_non_rt)", refusal);
  std::thread telemetry_thread([this] { TelemetryThreadMain(); });
  std::thread command_thread([this] { CommandThreadMain(); });
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);

  // This thread is the supervisor (docs/daemon.md): READY=1 after the first good cycle, a STATUS
  // line every second, and watchdog pings only while the RT loop advances, so that systemd's
  // WatchdogSec restarts a daemon whose RT loop is stuck.
  ServiceNotifier notifier;
  const auto ping_period = std::chrono::microseconds(notifier.watchdog_usec() / 2);
  auto next_ping = std::chrono::steady_clock::now(), next_status = next_ping;
  uint64_t pinged_cycle = 0;
  const auto hang_ns = static_cast<int64_t>(config_.safety.hang_ms * 1e6);
  uint64_t interrupted_call = 0;
  notifier.Status("rig '" + config_.rig.name + "': waiting for the first good cycle");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.duration_s);
  while (!TerminationRequested() && !stop_requested_.load() && !(options_.duration_s > 0 && std::chrono::steady_clock::now() >= deadline)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const auto now = std::chrono::steady_clock::now();
    // Hang watchdog: a controller call running for longer than safety.hang_ms is interrupted
    // (the RT thread gets back from it in the crash guard, and quarantines the controller).
    const uint64_t call = plugin_calls_.load(std::memory_order_acquire);
    const int64_t since = plugin_call_since_ns_.load(std::memory_order_acquire);
    if (since > 0 && MonotonicNowNs() - since > hang_ns && call != interrupted_call && call == plugin_calls_.load(std::memory_order_acquire)) {
      interrupted_call = call;
      rt::InterruptGuardedCall(rt_thread.native_handle());
    }
    const uint64_t cycle = stats_.cycle.load();
    const auto safety = static_cast<Safety>(stats_.safety.load());
    if (!notifier.ready_sent() && cycle > 0 && safety == Safety::kOk) {
      notifier.Ready(ServiceStatus());
      event_log_->Report(Severity::kInfo, "ready", cycle, "first good cycle, ready");
    }
    if (notifier.watchdog_usec() > 0 && now >= next_ping) {
      if (cycle != pinged_cycle) notifier.Watchdog();
      pinged_cycle = cycle;
      next_ping = now + ping_period;
    }
    if (TakeHangup()) {
      notifier.Status("rig '" + config_.rig.name + "': reloading controller parameters");
      ReloadParameters();
    }
    if (now >= next_status) {
      notifier.Status(ServiceStatus());
      next_status = now + std::chrono::seconds(1);
    }
  }
  notifier.Stopping("rig '" + config_.rig.name + "': stopping, safe output applied");
  if (TerminationRequested()) {
    event_log_->Report(Severity::kInfo, "stop", stats_.cycle.load(), fmt::format("signal {} received: driving the rig to its safe output", TerminationSignal().load()));
  } else if (stop_requested_.load()) {
    event_log_->Report(Severity::kInfo, "stop", stats_.cycle.load(), "stop command: driving the rig to its safe output");
  } else {
    event_log_->Report(Severity::kInfo, "stop", stats_.cycle.load(), fmt::format("duration {} s reached: driving the rig to its safe output", options_.duration_s));
  }
  stop_.store(true);
  rt_thread.join();
  telemetry_thread.join();
  command_thread.join();
  DrainEvents();
  active_->Deactivate();
  event_log_->Report(Severity::kInfo, "stopped", stats_.cycle.load(), fmt::format("stopped after {} cycles ({} overruns)", stats_.cycle.load(), stats_.overruns.load()));
  return 0;
}

void Executive::RtThreadMain() {
  pthread_setname_np(pthread_self(), kRtThreadName);  // for ps, perf, and the RT-safety test's guard
  rt_request_.priority = config_.rt.priority;
  rt_request_.cpu = config_.rt.cpu;
  rt_request_.lock_memory = config_.rt.lock_memory;
  rt_request_.prefault_heap_bytes = config_.rt.prefault_heap_kib * 1024;
  rt_report_ = rt::ApplyRtRequest(rt_request_);
  rt_summary_ = rt_report_.Summary();
  // Any refusal (scheduling, affinity, memory locking) is fatal unless the deployment allows it.
  if (!rt_report_.Refusals(rt_request_).empty() && !config_.rt.allow_non_rt) {
    rt_setup_state_.store(-1);
    return;
  }
  try {
    rt::PrepareGuardedThread();  // the alternate signal stack, faulted in before the loop
  } catch (const std::exception&) {
    // Without it a controller's stack overflow cannot be caught; every other crash still is.
  }
  stats_.running.store(true);  // before the telemetry thread can start and see it
  rt_setup_state_.store(1);
  RtLoop();
}

void Executive::PublishCommand(const double* u, uint64_t for_sample_seq, uint32_t flags) noexcept {
  ipc::ActuatorCommand cmd;
  cmd.seq = ++command_seq_;
  cmd.t_cmd_ns = MonotonicNowNs();
  cmd.for_sample_seq = for_sample_seq;
  cmd.n = rig_.n_u;
  cmd.flags = flags;
  std::copy_n(u, rig_.n_u, cmd.u);
  (void)command_pub_->Publish(cmd);
}

void Executive::PostEvent(const RtEvent& event) noexcept {
  if (n_unsent_ > 0 || !events_.try_push(event)) {
    // Keep what the queue cannot take and retry next cycle. Beyond the spill's 16, the event is
    // lost (a retired controller then stays allocated): counted, and reported by the command
    // thread as an Event and in Status.
    if (n_unsent_ < unsent_.size()) {
      unsent_[n_unsent_++] = event;
    } else {
      rt_events_dropped_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void Executive::FlushEvents() noexcept {
  size_t sent = 0;
  while (sent < n_unsent_ && events_.try_push(unsent_[sent])) ++sent;
  std::copy(unsent_.begin() + static_cast<std::ptrdiff_t>(sent), unsent_.begin() + static_cast<std::ptrdiff_t>(n_unsent_), unsent_.begin());
  n_unsent_ -= sent;
}

void Executive::Answer(uint64_t cycle) noexcept {
  if (!current_scheduled_) {
    mailbox_.Reply(reply_);
    return;
  }
  // Nobody waits for a scheduled request: its outcome goes to the command thread's log.
  PostEvent({RtEvent::kScheduled, reply_.result == CommandResult::kOk ? reply_.effective_cycle : cycle,
             reply_.result == CommandResult::kOk ? Fault::kNone : (reply_.reason == Fault::kNone ? Fault::kNone : reply_.reason), nullptr,
             nullptr});
}

void Executive::ServeMailbox(uint64_t cycle) noexcept {
  if (reply_pending_) return;  // one request at a time; a shadow phase spans cycles
  RtRequestMessage request{};
  // A due schedule entry first (it must land on its cycle), then the mailbox.
  if (next_scheduled_ < schedule_.size() && schedule_[next_scheduled_].cycle <= cycle) {
    request = schedule_[next_scheduled_++].request;
    current_scheduled_ = true;
  } else if (mailbox_.TryReceive(request)) {
    current_scheduled_ = false;
  } else {
    return;
  }
  current_ = request;
  reply_ = RtReplyMessage{};
  reply_.effective_cycle = cycle;
  reply_.result = CommandResult::kOk;
  switch (request.kind) {
    case RtRequestMessage::kTimingReset:
      timing_.wake_latency.Reset();
      timing_.sample_age.Reset();
      timing_.controller_time.Reset();
      timing_.cycle_time.Reset();
      timing_.reset_cycle.store(cycle, std::memory_order_relaxed);
      Answer(cycle);
      return;
    case RtRequestMessage::kReference: {
      const uint32_t n = std::min(request.n_values, rig_.n_r);
      ramp_cycles_ = static_cast<uint64_t>(std::llround(request.ramp_s * config_.executive.rate_hz));
      ramp_start_cycle_ = cycle;
      for (uint32_t i = 0; i < n; ++i) {
        ramp_from_[i] = reference_[i];
        ramp_to_[i] = request.values[i];
        if (ramp_cycles_ == 0) reference_[i] = request.values[i];
      }
      Answer(cycle);
      return;
    }
    case RtRequestMessage::kReset:
      // Refused while the cause holds (a stale or bad sensor, an output outside the envelope).
      // A quarantined active controller cannot restart: swap to another one first.
      reply_.persists = active_->quarantined() ? Fault::kControllerCrash : supervisor_.Reset(have_fresh_now_);
      if (reply_.persists != Fault::kNone) {
        reply_.result = CommandResult::kRefused;
        reply_.effective_cycle = 0;
      } else {
        activated_ = false;  // bumpless restart from the safe output at the next good cycle
      }
      Answer(cycle);
      return;
    case RtRequestMessage::kSwap:
    case RtRequestMessage::kShadow:
      CloseWindows(cycle);  // a new request accepts what the last one committed
      candidate_ = request.candidate;
      candidate_slot_rt_ = request.candidate_slot;
      shadow_remaining_ = request.shadow_cycles;
      commit_after_shadow_ = request.kind == RtRequestMessage::kSwap;
      std::fill(std::begin(shadow_sum_sq_), std::end(shadow_sum_sq_), 0.0);
      if (shadow_remaining_ > 0) {
        candidate_slot_.store(candidate_slot_rt_, std::memory_order_release);
        reply_pending_ = true;  // answered when the shadow phase ends
      } else {
        pending_commit_ = true;  // committed in this cycle's control step
      }
      return;
    case RtRequestMessage::kParams:
      CloseWindows(cycle);
      reply_pending_ = true;  // applied, and answered, in this cycle's control step
      return;
  }
}

void Executive::CloseWindows(uint64_t cycle) noexcept {
  if (previous_ != nullptr) {
    PostEvent({RtEvent::kRetire, cycle, Fault::kNone, previous_, nullptr});
    previous_ = nullptr;
    previous_slot_rt_ = kNoSlot;
  }
  if (rollback_block_ != nullptr) {
    PostEvent({RtEvent::kReleaseBlock, cycle, Fault::kNone, active_, rollback_block_});
    rollback_block_ = nullptr;
  }
}

bool Executive::OutputHealthy(rl_status status, const double* u, int64_t took_ns, Fault* reason) const noexcept {
  if (status != RL_OK) {
    *reason = Fault::kControllerError;
    return false;
  }
  for (uint32_t i = 0; i < rig_.n_u; ++i) {
    if (!std::isfinite(u[i])) {
      *reason = Fault::kNonFiniteOutput;
      return false;
    }
  }
  if (budget_ns_ > 0 && took_ns > budget_ns_) {
    *reason = Fault::kTimeBudget;
    return false;
  }
  if (supervisor_.breach().fault != Fault::kNone) {  // this cycle's measurement is outside the envelope
    *reason = supervisor_.breach().fault;           // kEnvelope or kRate
    return false;
  }
  return true;
}

void Executive::LatchControllerFault(uint64_t cycle, Fault reason, rl_status status, const double* u, int64_t took_ns) noexcept {
  switch (reason) {
    case Fault::kNonFiniteOutput: {
      int32_t channel = 0;
      for (uint32_t i = 0; i < rig_.n_u; ++i) {
        if (!std::isfinite(u[i])) {
          channel = static_cast<int32_t>(i);
          break;
        }
      }
      supervisor_.Latch({Fault::kNonFiniteOutput, cycle, channel, u[channel], 0.0});
      break;
    }
    case Fault::kControllerError: supervisor_.Latch({Fault::kControllerError, cycle, -1, static_cast<double>(status), 0.0}); break;
    case Fault::kEnvelope:
    case Fault::kRate: supervisor_.Latch(supervisor_.breach()); break;
    case Fault::kTimeBudget:
      supervisor_.Latch({Fault::kTimeBudget, cycle, 1, 1e-3 * static_cast<double>(took_ns), 1e-3 * static_cast<double>(budget_ns_)});
      break;
    case Fault::kControllerCrash: supervisor_.Latch({Fault::kControllerCrash, cycle, -1, static_cast<double>(guard_signal_), 0.0}); break;
    case Fault::kControllerHang: supervisor_.Latch({Fault::kControllerHang, cycle, -1, static_cast<double>(guard_signal_), config_.safety.hang_ms}); break;
    default: break;  // the sensor's faults are latched by the supervisor itself
  }
}

template <typename F>
rl_status Executive::GuardedCall(ControllerInstance* c, int64_t start_ns, F&& call) noexcept {
  volatile rl_status status = RL_ERR_INTERNAL;  // written inside the guarded region
  int signal = 0;
  plugin_calls_.fetch_add(1, std::memory_order_acq_rel);
  plugin_call_since_ns_.store(start_ns, std::memory_order_release);
  const rt::GuardOutcome outcome = rt::RunGuarded([&] { status = call(); }, &signal);
  plugin_call_since_ns_.store(0, std::memory_order_release);
  if (outcome == rt::GuardOutcome::kReturned) return status;
  c->Quarantine();
  guard_failure_ = outcome == rt::GuardOutcome::kInterrupted ? Fault::kControllerHang : Fault::kControllerCrash;
  guard_signal_ = signal;
  return RL_ERR_INTERNAL;
}

void Executive::CommitCandidate(uint64_t cycle) noexcept {
  // The candidate takes over in this very cycle, seeded where the rig is.
  pending_commit_ = false;
  if (active_->quarantined()) {
    // Nothing to roll back to: the crashed controller goes (its code is never called again).
    PostEvent({RtEvent::kRetire, cycle, Fault::kNone, active_, nullptr});
    previous_ = nullptr;
    previous_slot_rt_ = kNoSlot;
  } else {
    previous_ = active_;
    previous_slot_rt_ = active_slot_rt_;
  }
  active_ = candidate_;
  active_slot_rt_ = candidate_slot_rt_;
  candidate_ = nullptr;
  candidate_slot_rt_ = kNoSlot;
  active_slot_.store(active_slot_rt_, std::memory_order_release);
  candidate_slot_.store(kNoSlot, std::memory_order_release);
  activated_ = false;
  rollback_until_cycle_ = cycle + window_cycles_;
  stats_.swaps.store(stats_.swaps.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  reply_.effective_cycle = cycle;
  reply_.result = CommandResult::kOk;
  Answer(cycle);
  reply_pending_ = false;
}

bool Executive::ControlStep(uint64_t cycle, const rl_update_in& in, double* u) noexcept {
  const uint32_t n_u = rig_.n_u;
  const rl_seed seed{in.y, in.r, last_u_};
  if (pending_commit_) CommitCandidate(cycle);
  if (!activated_) activated_ = GuardedCall(active_, MonotonicNowNs(), [&] { return active_->Activate(seed); }) == RL_OK;
  // Live parameters: exchanged in at this boundary, the old ones kept for the rollback window.
  if (reply_pending_ && current_.kind == RtRequestMessage::kParams) {
    active_->ApplyParams(current_.block, seed);
    rollback_block_ = current_.block;
    params_rollback_until_cycle_ = cycle + window_cycles_;
    reply_.effective_cycle = cycle;
    Answer(cycle);
    reply_pending_ = false;
  }

  rl_update_out out{u};
  Fault reason = Fault::kNone;
  // The active controller's step, timed and judged (run again after a rollback).
  auto step = [&]() noexcept {
    const int64_t t0 = MonotonicNowNs();
    guard_failure_ = Fault::kNone;
    const rl_status st = activated_ ? GuardedCall(active_, t0, [&] { return active_->Update(in, out); }) : RL_ERR_INTERNAL;
    const int64_t took = MonotonicNowNs() - t0;
    if (guard_failure_ != Fault::kNone || active_->quarantined()) {
      reason = guard_failure_ != Fault::kNone ? guard_failure_ : Fault::kControllerCrash;  // a crash in activate, too
      last_took_ns_ = took;
      return false;
    }
    timing_.controller_time.Record(took);
    last_took_ns_ = took;
    last_status_ = st;
    return OutputHealthy(st, u, took, &reason);
  };
  bool healthy = step();

  // Automatic rollback inside the window: the previous controller (or parameters) takes the rig
  // back in the same cycle, so no cycle goes without a controller.
  if (!healthy && previous_ != nullptr) {
    ControllerInstance* failed = active_;
    active_ = previous_;
    active_slot_rt_ = previous_slot_rt_;
    previous_ = nullptr;
    previous_slot_rt_ = kNoSlot;
    active_slot_.store(active_slot_rt_, std::memory_order_release);
    PostEvent({RtEvent::kRolledBack, cycle, reason, failed, nullptr});
    PostEvent({RtEvent::kRetire, cycle, reason, failed, nullptr});
    stats_.rollbacks.store(stats_.rollbacks.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    activated_ = active_->Activate(seed) == RL_OK;
    healthy = step();
  } else if (!healthy && rollback_block_ != nullptr) {
    active_->ApplyParams(rollback_block_, seed);  // the old parameters back
    PostEvent({RtEvent::kParamsRolledBack, cycle, reason, active_, nullptr});
    PostEvent({RtEvent::kReleaseBlock, cycle, reason, active_, rollback_block_});
    rollback_block_ = nullptr;
    stats_.rollbacks.store(stats_.rollbacks.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    healthy = step();
  }
  // Windows closing: the previous controller and parameters are retired off the RT thread.
  if ((previous_ != nullptr && cycle >= rollback_until_cycle_) || (rollback_block_ != nullptr && cycle >= params_rollback_until_cycle_)) {
    CloseWindows(cycle);
  }

  // Shadow: the candidate runs on the same inputs, its output compared and never applied.
  if (candidate_ != nullptr && shadow_remaining_ > 0) {
    double shadow_u[ipc::kMaxChannels];
    rl_update_out shadow_out{shadow_u};
    const bool first = shadow_remaining_ == current_.shadow_cycles;
    guard_failure_ = Fault::kNone;
    const rl_status cst = first ? GuardedCall(candidate_, MonotonicNowNs(), [&] { return candidate_->Activate(seed); }) : RL_OK;
    const int64_t c0 = MonotonicNowNs();  // the candidate's update alone is judged against the budget
    const rl_status cs = cst == RL_OK ? GuardedCall(candidate_, c0, [&] { return candidate_->Update(in, shadow_out); }) : cst;
    Fault creason = guard_failure_;
    if (creason != Fault::kNone || !OutputHealthy(cs, shadow_u, MonotonicNowNs() - c0, &creason)) {
      reply_.result = CommandResult::kRefused;
      reply_.reason = creason;
      reply_.effective_cycle = 0;
      reply_.shadow_cycles = current_.shadow_cycles - shadow_remaining_;
      PostEvent({RtEvent::kRetire, cycle, creason, candidate_, nullptr});
      candidate_ = nullptr;
      candidate_slot_.store(kNoSlot, std::memory_order_release);
      shadow_remaining_ = 0;
      Answer(cycle);
      reply_pending_ = false;
    } else {
      for (uint32_t i = 0; i < n_u; ++i) {
        const double d = shadow_u[i] - (healthy ? u[i] : safe_u_[i]);
        reply_.max_abs_diff[i] = std::max(reply_.max_abs_diff[i], std::abs(d));
        shadow_sum_sq_[i] += d * d;
      }
      if (--shadow_remaining_ == 0) {
        reply_.shadow_cycles = current_.shadow_cycles;
        for (uint32_t i = 0; i < n_u; ++i) reply_.rms_diff[i] = std::sqrt(shadow_sum_sq_[i] / static_cast<double>(current_.shadow_cycles));
        if (commit_after_shadow_) {
          pending_commit_ = true;  // next cycle's boundary
        } else {
          PostEvent({RtEvent::kRetire, cycle, Fault::kNone, candidate_, nullptr});
          candidate_ = nullptr;
          candidate_slot_.store(kNoSlot, std::memory_order_release);
          reply_.effective_cycle = cycle;
          Answer(cycle);
          reply_pending_ = false;
        }
      }
    }
  }

  // Outside a rollback window, one cycle over the budget is a strike: the supervisor latches
  // time_budget after safety.budget_strikes in a row (a VM's single hiccup must not stop a rig).
  const bool over_budget = budget_ns_ > 0 && last_took_ns_ > budget_ns_;
  if (!healthy && reason == Fault::kTimeBudget) {
    healthy = !supervisor_.CountBudget(cycle, true, 1e-3 * static_cast<double>(last_took_ns_), 1e-3 * static_cast<double>(budget_ns_));
    if (healthy) return true;
  } else {
    (void)supervisor_.CountBudget(cycle, over_budget, 0.0, 0.0);
  }
  if (!healthy) {
    // A controller fault outside any window: latched until `rotorlab reset`.
    if (reason != Fault::kTimeBudget) LatchControllerFault(cycle, reason, last_status_, u, last_took_ns_);
    activated_ = false;
    return false;
  }
  return true;
}

void Executive::RtLoop() noexcept {
  const auto period_ns = static_cast<int64_t>(std::llround(1e9 / config_.executive.rate_hz));
  const auto stale_after_ns = static_cast<int64_t>(config_.executive.sensor_timeout_ms * 1e6);
  const uint32_t n_y = rig_.n_y, n_u = rig_.n_u, n_r = rig_.n_r;
  // Timing modes (design.md §1): timer = own absolute deadlines; sensor = a cycle per arriving
  // sample (or per timeout, which is a missed sample); lockstep = a cycle per sample and nothing
  // else, on the simulator's time, so that a run is reproducible.
  const bool timer_mode = config_.executive.timing == "timer";
  const bool lockstep = config_.executive.timing == "lockstep";
  const bool lossless_wait = lockstep && config_.telemetry.lossless;
  rt::PeriodicTimer timer(period_ns);
  ipc::SensorSample sample;
  uint64_t last_seq = 0;
  int64_t last_fresh_ns = 0;
  uint64_t last_fresh_cycle = 0;
  bool have_sample = false;
  int64_t prev_wake_ns = 0;
  uint64_t cycle = 0;
  uint64_t missed_samples = 0;
  timer.Start();

  while (!stop_.load(std::memory_order_relaxed)) {
    rt::WakeInfo wake{};
    if (timer_mode) {
      wake = timer.Wait();
    } else {
      const bool arrived = sensor_sub_->WaitForData(lockstep ? 50'000'000 : stale_after_ns);
      if (!arrived) {
        if (lockstep) continue;  // time stands still until the simulator publishes
        ++missed_samples;        // sensor mode: no sample within the timeout
        stats_.missed.store(missed_samples, std::memory_order_relaxed);
      }
      wake.woke_ns = MonotonicNowNs();
    }
    // 1. The newest sample; fresh only if its sequence number advanced (a still rig repeats values).
    const bool fresh = sensor_sub_->TakeNewest(sample) && sample.seq != last_seq && sample.n >= n_y;
    if (fresh) {
      last_seq = sample.seq;
      last_fresh_ns = wake.woke_ns;
      last_fresh_cycle = cycle + 1;  // this cycle's number, counted below
      have_sample = true;
      stats_.sensor_samples.store(stats_.sensor_samples.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } else if (lockstep) {
      continue;  // nothing new (a repeated wake-up): no cycle, no command
    }
    ++cycle;
    // 0. A request from the command thread takes effect here, at the cycle boundary.
    FlushEvents();
    ServeMailbox(cycle);
    if (ramp_cycles_ > 0) {
      const double a = std::min(1.0, static_cast<double>(cycle - ramp_start_cycle_) / static_cast<double>(ramp_cycles_));
      for (uint32_t i = 0; i < n_r; ++i) reference_[i] = ramp_from_[i] + a * (ramp_to_[i] - ramp_from_[i]);
      if (a >= 1.0) ramp_cycles_ = 0;
    }
    // In lockstep the loop runs on the simulator's clock: the sample's time, the nominal period.
    const int64_t t_ns = lockstep ? sample.t_sample_ns : wake.woke_ns - start_ns_;
    // 2. The supervisor judges the measurement: its age (by sequence number), finiteness, envelope
    // and rate. In lockstep time stands still between samples, so a sample is never old.
    const int64_t age_ns = have_sample && !lockstep ? wake.woke_ns - last_fresh_ns : 0;
    const SafetySupervisor::SensorVerdict verdict = supervisor_.CheckSensor(cycle, have_sample, fresh, age_ns, sample.y, sample.t_sample_ns);
    have_fresh_now_ = have_sample && age_ns <= stale_after_ns;

    // 3. Controller, or the safe output when the sensor data or the controller cannot be trusted.
    double u[ipc::kMaxChannels];
    Safety safety = Safety::kOk;
    if (verdict == SafetySupervisor::SensorVerdict::kWaiting || verdict == SafetySupervisor::SensorVerdict::kStale) {
      safety = verdict == SafetySupervisor::SensorVerdict::kWaiting ? Safety::kWaitingForSensor : Safety::kSensorStale;
      std::copy_n(safe_u_, n_u, u);
      activated_ = false;  // re-activate (bumpless) once samples are fresh again
      stats_.stale_cycles.store(stats_.stale_cycles.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } else if (supervisor_.latched()) {
      safety = Safety::kFault;
      std::copy_n(safe_u_, n_u, u);
      // A swap while latched commits now (away from a crashed controller, say); the new
      // controller starts, bumplessly, only after the reset.
      if (pending_commit_) CommitCandidate(cycle);
      activated_ = false;
      if (!fresh) stats_.stale_cycles.store(stats_.stale_cycles.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } else {
      const double nominal_s = 1e-9 * static_cast<double>(period_ns);
      const double measured_s = prev_wake_ns > 0 && !lockstep ? 1e-9 * static_cast<double>(wake.woke_ns - prev_wake_ns) : nominal_s;
      // dt clamped before the math (style.md habit 11): a late wake-up must not kick the integrators.
      const rl_update_in in{cycle, NsToSeconds(t_ns), nominal_s, std::clamp(measured_s, 0.5 * nominal_s, 2.0 * nominal_s), sample.y, reference_};
      if (!ControlStep(cycle, in, u)) {
        safety = Safety::kFault;
        std::copy_n(safe_u_, n_u, u);
      }
    }
    // A fault latched this cycle (by the sensor check or the controller's): to the event log.
    if (supervisor_.faults_latched() != faults_reported_) {
      faults_reported_ = supervisor_.faults_latched();
      RtEvent e{RtEvent::kFault, cycle, Fault::kNone, nullptr, nullptr};
      e.fault = supervisor_.latched_fault();
      PostEvent(e);
    }
    // 4. Actuator limits.
    for (uint32_t i = 0; i < n_u; ++i) u[i] = std::clamp(u[i], rig_.u_min[i], rig_.u_max[i]);

    // 5. Publish.
    PublishCommand(u, last_seq, safety == Safety::kOk ? ipc::kCommandNone : ipc::kCommandSafe);
    std::copy_n(u, n_u, last_u_);

    // 6. Telemetry record (drop and count when the ring is full).
    TelemetryRecord rec;
    rec.cycle = cycle;
    rec.fresh_cycle = last_fresh_cycle;
    rec.t_ns = t_ns;
    rec.n_y = static_cast<uint8_t>(n_y);
    rec.n_r = static_cast<uint8_t>(n_r);
    rec.n_u = static_cast<uint8_t>(n_u);
    rec.safety = safety;
    rec.controller_slot = static_cast<uint8_t>(active_slot_rt_);
    std::copy_n(sample.y, n_y, rec.y);
    std::copy_n(reference_, n_r, rec.r);
    std::copy_n(u, n_u, rec.u);
    // Lossless telemetry in lockstep: time stands still while the telemetry thread catches up,
    // so an experiment's record has every cycle. Elsewhere the ring drops and counts.
    while (lossless_wait && ring_.full() && !stop_.load(std::memory_order_relaxed)) rt::SleepUntilNs(MonotonicNowNs() + 20'000);
    (void)ring_.try_push(rec);

    // 7. Timing. Lockstep runs on simulated time: its wake-ups have no deadline and its samples
    // carry simulated timestamps, so only the work is measured there.
    const int64_t end_ns = MonotonicNowNs();
    if (timer_mode) timing_.wake_latency.Record(wake.wake_latency_ns);
    else if (!lockstep) timing_.wake_latency.Record(wake.woke_ns - sample.t_sample_ns);
    if (!lockstep && have_sample) timing_.sample_age.Record(wake.woke_ns - sample.t_sample_ns);
    timing_.cycle_time.Record(end_ns - wake.woke_ns);
    stats_.cycle.store(cycle, std::memory_order_relaxed);
    stats_.commands.store(command_seq_, std::memory_order_relaxed);
    stats_.overruns.store(timer.overruns(), std::memory_order_relaxed);
    if (timer_mode) stats_.missed.store(timer.missed_boundaries(), std::memory_order_relaxed);
    stats_.safety.store(static_cast<uint8_t>(safety), std::memory_order_relaxed);
    prev_wake_ns = wake.woke_ns;
  }
  // Stopping: the rig's safe output, marked final, so the driver knows no command follows. Any
  // candidate or warm previous controller goes back for destruction.
  PublishCommand(safe_u_, last_seq, ipc::kCommandSafe | ipc::kCommandFinal);
  if (reply_pending_) {
    reply_.result = CommandResult::kRefused;
    reply_.reason = Fault::kNone;
    reply_.effective_cycle = 0;
    Answer(cycle);
    reply_pending_ = false;
    if (current_.kind == RtRequestMessage::kParams) PostEvent({RtEvent::kReleaseBlock, cycle, Fault::kNone, active_, current_.block});
  }
  if (candidate_ != nullptr) PostEvent({RtEvent::kRetire, cycle, Fault::kNone, candidate_, nullptr});
  if (previous_ != nullptr) PostEvent({RtEvent::kRetire, cycle, Fault::kNone, previous_, nullptr});
  if (rollback_block_ != nullptr) PostEvent({RtEvent::kReleaseBlock, cycle, Fault::kNone, active_, rollback_block_});
  candidate_ = previous_ = nullptr;
  rollback_block_ = nullptr;
  FlushEvents();
  stats_.running.store(false, std::memory_order_relaxed);
}

}  // namespace rotorlab::daemon
