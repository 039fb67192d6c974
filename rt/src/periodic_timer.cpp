#include "rotorlab/rt/periodic_timer.hpp"

#include <cerrno>
#include <ctime>

#include "rotorlab/common/time.hpp"

namespace rotorlab::rt {

void SleepUntilNs(int64_t deadline_ns) noexcept {
  const timespec ts = ToTimespec(deadline_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

PeriodicTimer::PeriodicTimer(int64_t period_ns) noexcept : period_ns_(period_ns > 0 ? period_ns : 1) {}

void PeriodicTimer::Start() noexcept { StartAt(MonotonicNowNs() + period_ns_); }

void PeriodicTimer::StartAt(int64_t first_deadline_ns) noexcept {
  next_deadline_ns_ = first_deadline_ns;
  overruns_ = 0;
  missed_ = 0;
}

WakeInfo PeriodicTimer::Wait() noexcept {
  WakeInfo info;
  const int64_t now = MonotonicNowNs();
  if (now >= next_deadline_ns_) {
    // Overrun: the work of the previous cycle ran past this boundary. Skip to the next boundary in
    // the future instead of running back-to-back cycles.
    ++overruns_;
    const int64_t behind = now - next_deadline_ns_;
    const auto skip = static_cast<uint64_t>(behind / period_ns_) + 1;
    info.skipped = skip;
    missed_ += skip;
    next_deadline_ns_ += static_cast<int64_t>(skip) * period_ns_;
  }
  SleepUntilNs(next_deadline_ns_);
  info.deadline_ns = next_deadline_ns_;
  info.woke_ns = MonotonicNowNs();
  info.wake_latency_ns = info.woke_ns - info.deadline_ns;
  next_deadline_ns_ += period_ns_;
  return info;
}

}  // namespace rotorlab::rt
