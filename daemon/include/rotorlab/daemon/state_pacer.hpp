#pragma once
// When the telemetry thread looks at the ring (docs/monitoring.md "How fresh State is"). The RT
// thread pushes a record every cycle and may make no system call to wake anyone; a thread that
// drains every few milliseconds makes State that old at a monitor. So on the wall clock (timer and
// sensor timing) the thread sleeps until shortly before the next record it publishes is due (the
// last published record's push time plus decimation periods), polls for it around that time, and
// looks again every quarter millisecond while it is late (a VM's stalled cycle). Pure: times are
// CLOCK_MONOTONIC [ns], given by the caller.
//
// Not realtime-safe (the telemetry thread's); it allocates nothing and makes no call.

#include <algorithm>
#include <cstdint>

namespace rotorlab::daemon {

class StatePacer {
 public:
  /// The longest the thread sleeps between looks (the ring must not fill): 5 ms, as before pacing.
  static constexpr int64_t kMaxSleepNs = 5'000'000;
  /// How early the thread wakes before a due record: a normal thread's sleep ends late by tens to
  /// a hundred microseconds on an idle PC (more in a VM, more under load).
  static constexpr int64_t kLeadNs = 200'000;
  /// How long past a due time it keeps polling before it sleeps in steps.
  static constexpr int64_t kPollPastDueNs = 200'000;
  /// The step while a record is late, until one interval past its due time; after that the loop
  /// has stalled (or lost its sensor) and the thread looks every kMaxSleepNs.
  static constexpr int64_t kLateStepNs = 250'000;

  /// `interval_ns`: between published States (decimation × period).
  explicit StatePacer(int64_t interval_ns) noexcept : interval_ns_(std::max<int64_t>(interval_ns, 1)) {}

  /// A State was published from the record the RT thread pushed at `pushed_ns`.
  void Published(int64_t pushed_ns) noexcept {
    due_ns_ = pushed_ns + interval_ns_;
    have_published_ = true;
  }

  /// When the next record to publish is due (meaningful once one was published).
  [[nodiscard]] int64_t DueNs() const noexcept { return due_ns_; }

  /// Poll (do not sleep) at `now_ns`: within the lead before the due record or shortly past it.
  [[nodiscard]] bool ShouldPoll(int64_t now_ns) const noexcept {
    return have_published_ && now_ns >= due_ns_ - Lead() && now_ns <= due_ns_ + PollPastDue();
  }

  /// Sleep until this at `now_ns` (never past now + kMaxSleepNs).
  [[nodiscard]] int64_t WakeAtNs(int64_t now_ns) const noexcept {
    const int64_t idle = now_ns + std::min(kMaxSleepNs, interval_ns_);
    if (!have_published_) return idle;
    if (now_ns < due_ns_ - Lead()) return std::min(due_ns_ - Lead(), now_ns + kMaxSleepNs);
    if (now_ns <= due_ns_ + interval_ns_) return now_ns + std::min(kLateStepNs, interval_ns_ / 4);
    return idle;
  }

 private:
  // Short intervals get a shorter lead and poll window, so that polling takes at most a tenth and
  // a fifth of the time.
  [[nodiscard]] int64_t Lead() const noexcept { return std::min(kLeadNs, interval_ns_ / 10); }
  [[nodiscard]] int64_t PollPastDue() const noexcept { return std::min(kPollPastDueNs, interval_ns_ / 5); }

  int64_t interval_ns_;
  int64_t due_ns_ = 0;
  bool have_published_ = false;
};

}  // namespace rotorlab::daemon
