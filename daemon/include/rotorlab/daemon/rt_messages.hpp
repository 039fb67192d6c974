#pragma once
// What crosses between the RT thread and the command side (docs/architecture.md): a request at a
// cycle boundary and its reply (through rt::Mailbox, one in flight), and the RT thread's events
// (things to destroy off the RT thread, things to report) through a lock-free queue.
//
// RtRequest, RtReply and RtEvent are PODs. RtEventQueue::Post and Flush are realtime-safe (the RT
// thread's); TryPop is the command thread's; dropped() any thread's.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "rotorlab/daemon/safety_supervisor.hpp"
#include "rotorlab/host/plugin_host.hpp"
#include "rotorlab/ipc/messages.hpp"
#include "rotorlab/protocol/command.hpp"
#include "rotorlab/rt/mailbox.hpp"
#include "rotorlab/rt/spsc_ring.hpp"

namespace rotorlab::daemon {

class ExcitationSchedule;

/// A request the command side prepared (candidates created and configured, parameter blocks
/// built) for the RT thread to apply at a cycle boundary.
struct RtRequest {
  enum class Kind : uint32_t { kTimingReset, kSwap, kShadow, kReference, kParams, kReset, kExcite };
  Kind kind = Kind::kTimingReset;
  host::ControllerInstance* candidate = nullptr;  ///< kSwap, kShadow: owned by the command side
  uint32_t candidate_slot = 0;                    ///< its ControllerNames slot
  uint64_t shadow_cycles = 0;                     ///< kSwap (0: none), kShadow
  rl_param_block* block = nullptr;                ///< kParams: prepared by the active instance
  double values[ipc::kMaxChannels] = {};          ///< kReference [output units]
  uint32_t n_values = 0;
  double ramp_s = 0.0;                            ///< kReference
  ExcitationSchedule* excitation = nullptr;       ///< kExcite: owned by the command side, timed from the cycle it is applied at
};

struct RtReply {
  uint64_t effective_cycle = 0;  ///< the cycle it took effect at (0: not applied)
  protocol::CommandResult result = protocol::CommandResult::kOk;
  Fault reason = Fault::kNone;    ///< a refused candidate: why
  Fault persists = Fault::kNone;  ///< a refused reset: what still holds
  uint64_t shadow_cycles = 0;     ///< cycles shadowed
  double max_abs_diff[ipc::kMaxChannels] = {};  ///< shadow against active output, per input
  double rms_diff[ipc::kMaxChannels] = {};
};

using RtMailbox = rt::Mailbox<RtRequest, RtReply>;

/// RT → command thread: things to destroy or report, in order.
struct RtEvent {
  enum class Kind : uint8_t { kRetire, kReleaseBlock, kRolledBack, kParamsRolledBack, kFault, kScheduled };
  Kind kind = Kind::kRetire;
  uint64_t cycle = 0;
  Fault reason = Fault::kNone;                   ///< kRolledBack, kParamsRolledBack, kScheduled (refused)
  bool refused = false;                          ///< kScheduled: the action was refused
  host::ControllerInstance* instance = nullptr;  ///< kRetire, kReleaseBlock, kRolledBack, kParamsRolledBack
  rl_param_block* block = nullptr;               ///< kReleaseBlock
  FaultRecord fault{};                           ///< kFault: what the supervisor latched
};

/// The RT thread's event queue: a lock-free ring to the command thread, and a spill of 16 for
/// when the ring is full (retried every cycle). Beyond the spill an event is lost: counted in
/// dropped(), which the command thread reports as an Event and Status shows (a retired
/// controller then stays allocated until the daemon exits).
class RtEventQueue {
 public:
  /// RT-safe. Queue `event` behind any spilled ones.
  void Post(const RtEvent& event) noexcept {
    if (n_unsent_ > 0 || !ring_.try_push(event)) {
      if (n_unsent_ < unsent_.size()) unsent_[n_unsent_++] = event;
      else dropped_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  /// RT-safe. Move spilled events into the ring, oldest first, as far as it takes them.
  void Flush() noexcept {
    size_t sent = 0;
    while (sent < n_unsent_ && ring_.try_push(unsent_[sent])) ++sent;
    for (size_t i = sent; i < n_unsent_; ++i) unsent_[i - sent] = unsent_[i];
    n_unsent_ -= sent;
  }
  /// Command thread.
  bool TryPop(RtEvent& out) noexcept { return ring_.try_pop(out); }
  /// Events lost so far (any thread).
  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  rt::SpscRing<RtEvent, 64> ring_;
  std::array<RtEvent, 16> unsent_{};  // RT thread only
  size_t n_unsent_ = 0;
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace rotorlab::daemon
