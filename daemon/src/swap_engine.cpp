#include "rotorlab/daemon/swap_engine.hpp"

#include <algorithm>
#include <cmath>

#include "rotorlab/common/time.hpp"
#include "rotorlab/rt/crash_guard.hpp"

namespace rotorlab::daemon {

using Kind = RtRequest::Kind;
using EventKind = RtEvent::Kind;

SwapEngine::SwapEngine(const host::RigShape& rig, SwapLimits limits, SafetySupervisor& supervisor, RequestPort& port, RtEventQueue& events,
                       ControllerNames& names, LoopStats& stats, LoopTiming& timing, const double* safe_u, host::ControllerInstance* initial,
                       uint32_t initial_slot)
    : rig_(rig),
      limits_(limits),
      supervisor_(supervisor),
      port_(port),
      events_(events),
      names_(names),
      stats_(stats),
      timing_(timing),
      safe_u_(safe_u),
      active_(initial),
      active_slot_(initial_slot) {
  names_.PublishActive(active_slot_);
}

void SwapEngine::Finish(uint64_t cycle) noexcept {
  port_.Answer(cycle, reply_);
  reply_pending_ = false;
}

void SwapEngine::CountSwap() noexcept { stats_.swaps.store(stats_.swaps.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed); }
void SwapEngine::CountRollback() noexcept { stats_.rollbacks.store(stats_.rollbacks.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed); }

void SwapEngine::Begin(uint64_t cycle, const RtRequest& request, bool sensor_fresh) noexcept {
  current_ = request;
  reply_ = RtReply{};
  reply_.effective_cycle = cycle;
  reply_.result = protocol::CommandResult::kOk;
  switch (request.kind) {
    case Kind::kReset:
      // Refused while the cause holds (a stale or bad sensor, an output outside the envelope).
      // A quarantined active controller cannot restart: swap to another one first.
      reply_.persists = active_->quarantined() ? Fault::kControllerCrash : supervisor_.Reset(sensor_fresh);
      if (reply_.persists != Fault::kNone) {
        reply_.result = protocol::CommandResult::kRefused;
        reply_.effective_cycle = 0;
      } else {
        activated_ = false;  // bumpless restart from the safe output at the next good cycle
      }
      Finish(cycle);
      return;
    case Kind::kSwap:
    case Kind::kShadow:
      CloseWindows(cycle);  // a new request accepts what the last one committed
      candidate_ = request.candidate;
      candidate_slot_ = request.candidate_slot;
      shadow_remaining_ = request.shadow_cycles;
      commit_after_shadow_ = request.kind == Kind::kSwap;
      std::fill(std::begin(shadow_sum_sq_), std::end(shadow_sum_sq_), 0.0);
      if (shadow_remaining_ > 0) {
        names_.PublishCandidate(candidate_slot_);
        reply_pending_ = true;  // answered when the shadow phase ends
      } else {
        pending_commit_ = true;  // committed in this cycle's control step
      }
      return;
    case Kind::kParams:
      CloseWindows(cycle);
      reply_pending_ = true;  // applied, and answered, in the next good cycle's step
      return;
    case Kind::kTimingReset:
    case Kind::kReference:
    case Kind::kExcite:
      return;  // the control loop's own (not sent here)
  }
}

void SwapEngine::CloseWindows(uint64_t cycle) noexcept {
  if (previous_ != nullptr) {
    events_.Post({EventKind::kRetire, cycle, Fault::kNone, false, previous_, nullptr});
    previous_ = nullptr;
    previous_slot_ = ControllerNames::kNoSlot;
  }
  if (rollback_block_ != nullptr) {
    events_.Post({EventKind::kReleaseBlock, cycle, Fault::kNone, false, active_, rollback_block_});
    rollback_block_ = nullptr;
  }
}

template <typename F>
rl_status SwapEngine::GuardedCall(host::ControllerInstance* c, int64_t start_ns, F&& call) noexcept {
  volatile rl_status status = RL_ERR_INTERNAL;  // written inside the guarded region
  int signal = 0;
  calls_.calls.fetch_add(1, std::memory_order_acq_rel);
  calls_.since_ns.store(start_ns, std::memory_order_release);
  const rt::GuardOutcome outcome = rt::RunGuarded([&] { status = call(); }, &signal);
  calls_.since_ns.store(0, std::memory_order_release);
  if (outcome == rt::GuardOutcome::kReturned) return status;
  c->Quarantine();
  guard_failure_ = outcome == rt::GuardOutcome::kInterrupted ? Fault::kControllerHang : Fault::kControllerCrash;
  guard_signal_ = signal;
  return RL_ERR_INTERNAL;
}

void SwapEngine::CommitCandidate(uint64_t cycle) noexcept {
  // The candidate takes over in this very cycle, seeded where the rig is.
  pending_commit_ = false;
  if (active_->quarantined()) {
    // Nothing to roll back to: the crashed controller goes (its code is never called again).
    events_.Post({EventKind::kRetire, cycle, Fault::kNone, false, active_, nullptr});
    previous_ = nullptr;
    previous_slot_ = ControllerNames::kNoSlot;
  } else {
    previous_ = active_;
    previous_slot_ = active_slot_;
  }
  active_ = candidate_;
  active_slot_ = candidate_slot_;
  candidate_ = nullptr;
  candidate_slot_ = ControllerNames::kNoSlot;
  names_.PublishActive(active_slot_);
  names_.PublishCandidate(ControllerNames::kNoSlot);
  activated_ = false;
  rollback_until_cycle_ = cycle + limits_.window_cycles;
  CountSwap();
  reply_.effective_cycle = cycle;
  reply_.result = protocol::CommandResult::kOk;
  Finish(cycle);
}

bool SwapEngine::OutputHealthy(rl_status status, const double* u, int64_t took_ns, Fault* reason) const noexcept {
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
  if (limits_.budget_ns > 0 && took_ns > limits_.budget_ns) {
    *reason = Fault::kTimeBudget;
    return false;
  }
  if (supervisor_.breach().fault != Fault::kNone) {  // this cycle's measurement is outside the envelope
    *reason = supervisor_.breach().fault;           // kEnvelope or kRate
    return false;
  }
  return true;
}

void SwapEngine::LatchControllerFault(uint64_t cycle, Fault reason, const double* u) noexcept {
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
    case Fault::kControllerError: supervisor_.Latch({Fault::kControllerError, cycle, -1, static_cast<double>(last_status_), 0.0}); break;
    case Fault::kEnvelope:
    case Fault::kRate: supervisor_.Latch(supervisor_.breach()); break;
    case Fault::kControllerCrash: supervisor_.Latch({Fault::kControllerCrash, cycle, -1, static_cast<double>(guard_signal_), 0.0}); break;
    case Fault::kControllerHang: supervisor_.Latch({Fault::kControllerHang, cycle, -1, static_cast<double>(guard_signal_), limits_.hang_ms}); break;
    default: break;  // time_budget: CountBudget latches it; the sensor's faults: the supervisor's own
  }
}

void SwapEngine::Hold(uint64_t cycle, bool latched) noexcept {
  if (latched && pending_commit_) CommitCandidate(cycle);
  activated_ = false;  // re-activate (bumpless) at the next good cycle
}

bool SwapEngine::Step(uint64_t cycle, const rl_update_in& in, const double* u_last, double* u) noexcept {
  const rl_seed seed{in.y, in.r, u_last};
  if (pending_commit_) CommitCandidate(cycle);
  if (!activated_) activated_ = GuardedCall(active_, MonotonicNowNs(), [&] { return active_->Activate(seed); }) == RL_OK;
  // Live parameters: exchanged in at this boundary, the old ones kept for the rollback window.
  if (reply_pending_ && current_.kind == Kind::kParams) {
    active_->ApplyParams(current_.block, seed);
    rollback_block_ = current_.block;
    params_rollback_until_cycle_ = cycle + limits_.window_cycles;
    reply_.effective_cycle = cycle;
    Finish(cycle);
  }

  rl_update_out out{u};
  Fault reason = Fault::kNone;
  // The active controller's step, timed and judged (run again after a rollback).
  auto step = [&]() noexcept {
    const int64_t t0 = MonotonicNowNs();
    guard_failure_ = Fault::kNone;
    const rl_status st = activated_ ? GuardedCall(active_, t0, [&] { return active_->Update(in, out); }) : RL_ERR_INTERNAL;
    const int64_t took = MonotonicNowNs() - t0;
    last_took_ns_ = took;
    if (guard_failure_ != Fault::kNone || active_->quarantined()) {
      reason = guard_failure_ != Fault::kNone ? guard_failure_ : Fault::kControllerCrash;  // a crash in activate, too
      return false;
    }
    timing_.controller_time.Record(took);
    last_status_ = st;
    return OutputHealthy(st, u, took, &reason);
  };
  bool healthy = step();

  // Automatic rollback inside the window: the previous controller (or parameters) takes the rig
  // back in the same cycle, so no cycle goes without a controller.
  if (!healthy && previous_ != nullptr) {
    host::ControllerInstance* failed = active_;
    active_ = previous_;
    active_slot_ = previous_slot_;
    previous_ = nullptr;
    previous_slot_ = ControllerNames::kNoSlot;
    names_.PublishActive(active_slot_);
    events_.Post({EventKind::kRolledBack, cycle, reason, false, failed, nullptr});
    events_.Post({EventKind::kRetire, cycle, reason, false, failed, nullptr});
    CountRollback();
    activated_ = active_->Activate(seed) == RL_OK;
    healthy = step();
  } else if (!healthy && rollback_block_ != nullptr) {
    active_->ApplyParams(rollback_block_, seed);  // the old parameters back
    events_.Post({EventKind::kParamsRolledBack, cycle, reason, false, active_, nullptr});
    events_.Post({EventKind::kReleaseBlock, cycle, reason, false, active_, rollback_block_});
    rollback_block_ = nullptr;
    CountRollback();
    healthy = step();
  }
  // Windows closing: the previous controller and parameters are retired off the RT thread.
  if ((previous_ != nullptr && cycle >= rollback_until_cycle_) || (rollback_block_ != nullptr && cycle >= params_rollback_until_cycle_)) {
    CloseWindows(cycle);
  }

  if (candidate_ != nullptr && shadow_remaining_ > 0) RunShadow(cycle, in, seed, healthy, u);

  // Outside a rollback window, one cycle over the budget is a strike: the supervisor latches
  // time_budget after safety.budget_strikes in a row (a VM's single hiccup must not stop a rig).
  const bool over_budget = limits_.budget_ns > 0 && last_took_ns_ > limits_.budget_ns;
  if (!healthy && reason == Fault::kTimeBudget) {
    healthy = !supervisor_.CountBudget(cycle, true, 1e-3 * static_cast<double>(last_took_ns_), 1e-3 * static_cast<double>(limits_.budget_ns));
    if (healthy) return true;
  } else {
    (void)supervisor_.CountBudget(cycle, over_budget, 0.0, 0.0);
  }
  if (!healthy) {
    // A controller fault outside any window: latched until `rotorlab reset`.
    LatchControllerFault(cycle, reason, u);
    activated_ = false;
    return false;
  }
  return true;
}

void SwapEngine::RunShadow(uint64_t cycle, const rl_update_in& in, const rl_seed& seed, bool healthy, const double* u) noexcept {
  // The candidate runs on the same inputs, its output compared and never applied.
  double shadow_u[ipc::kMaxChannels];
  rl_update_out shadow_out{shadow_u};
  const bool first = shadow_remaining_ == current_.shadow_cycles;
  guard_failure_ = Fault::kNone;
  const rl_status cst = first ? GuardedCall(candidate_, MonotonicNowNs(), [&] { return candidate_->Activate(seed); }) : RL_OK;
  const int64_t c0 = MonotonicNowNs();  // the candidate's update alone is judged against the budget
  const rl_status cs = cst == RL_OK ? GuardedCall(candidate_, c0, [&] { return candidate_->Update(in, shadow_out); }) : cst;
  Fault creason = guard_failure_;
  if (creason != Fault::kNone || !OutputHealthy(cs, shadow_u, MonotonicNowNs() - c0, &creason)) {
    reply_.result = protocol::CommandResult::kRefused;
    reply_.reason = creason;
    reply_.effective_cycle = 0;
    reply_.shadow_cycles = current_.shadow_cycles - shadow_remaining_;
    events_.Post({EventKind::kRetire, cycle, creason, false, candidate_, nullptr});
    candidate_ = nullptr;
    names_.PublishCandidate(ControllerNames::kNoSlot);
    shadow_remaining_ = 0;
    Finish(cycle);
    return;
  }
  const uint32_t n_u = rig_.n_u;
  for (uint32_t i = 0; i < n_u; ++i) {
    const double d = shadow_u[i] - (healthy ? u[i] : safe_u_[i]);
    reply_.max_abs_diff[i] = std::max(reply_.max_abs_diff[i], std::abs(d));
    shadow_sum_sq_[i] += d * d;
  }
  if (--shadow_remaining_ > 0) return;
  reply_.shadow_cycles = current_.shadow_cycles;
  for (uint32_t i = 0; i < n_u; ++i) reply_.rms_diff[i] = std::sqrt(shadow_sum_sq_[i] / static_cast<double>(current_.shadow_cycles));
  if (commit_after_shadow_) {
    pending_commit_ = true;  // next cycle's boundary
    return;
  }
  events_.Post({EventKind::kRetire, cycle, Fault::kNone, false, candidate_, nullptr});
  candidate_ = nullptr;
  names_.PublishCandidate(ControllerNames::kNoSlot);
  reply_.effective_cycle = cycle;
  Finish(cycle);
}

void SwapEngine::Stop(uint64_t cycle) noexcept {
  if (reply_pending_) {
    reply_.result = protocol::CommandResult::kRefused;
    reply_.reason = Fault::kNone;
    reply_.effective_cycle = 0;
    Finish(cycle);
    if (current_.kind == Kind::kParams) events_.Post({EventKind::kReleaseBlock, cycle, Fault::kNone, false, active_, current_.block});
  }
  if (candidate_ != nullptr) events_.Post({EventKind::kRetire, cycle, Fault::kNone, false, candidate_, nullptr});
  if (previous_ != nullptr) events_.Post({EventKind::kRetire, cycle, Fault::kNone, false, previous_, nullptr});
  if (rollback_block_ != nullptr) events_.Post({EventKind::kReleaseBlock, cycle, Fault::kNone, false, active_, rollback_block_});
  candidate_ = previous_ = nullptr;
  rollback_block_ = nullptr;
}

}  // namespace rotorlab::daemon
