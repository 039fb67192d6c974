#pragma once
// Real-time setup of the calling thread and process, in one place (style.md habit 13).
//
// Applies SCHED_FIFO at a priority, CPU affinity, mlockall and a prefaulted stack, and reports
// exactly what was obtained. Whether a refusal is fatal is the caller's policy (config key
// rt.allow_non_rt); this function only tries and tells.
//
// Not realtime-safe: call once on the thread that will become the RT thread, before its loop.

#include <string>

namespace rotorlab::rt {

struct RtRequest {
  int priority = 80;        ///< SCHED_FIFO priority, 1..99; 0 = do not ask for SCHED_FIFO
  int cpu = -1;             ///< CPU to pin to; −1 = leave affinity alone
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  size_t prefault_stack_bytes = 256 * 1024;
};

struct RtReport {
  bool fifo = false;
  int priority = 0;
  std::string fifo_error;   ///< why SCHED_FIFO was refused (empty when granted)
  bool pinned = false;
  int cpu = -1;
  std::string affinity_error;
  bool memory_locked = false;
  std::string mlock_error;  ///< e.g. the RLIMIT_MEMLOCK cap that refused mlockall
  size_t prefaulted_stack_bytes = 0;

  /// One line for logs and Status.
  [[nodiscard]] std::string Summary() const;
};

/// Try every item of the request on the calling thread. Never throws.
RtReport ApplyRtRequest(const RtRequest& request) noexcept;

}  // namespace rotorlab::rt
