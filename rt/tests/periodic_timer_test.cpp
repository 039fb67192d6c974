#include "rotorlab/rt/periodic_timer.hpp"

#include <gtest/gtest.h>

#include "rotorlab/common/time.hpp"

using rotorlab::MonotonicNowNs;
using rotorlab::rt::PeriodicTimer;

// Deadlines are exact multiples of the period from the start, whatever the wake-up jitter. On a
// loaded machine this (non-RT) test thread may overrun; then the skipped boundaries account
// exactly for the gap, so the grid is never lost.
TEST(PeriodicTimer, WakesOnAbsoluteBoundaries) {
  constexpr int64_t kPeriod = 2'000'000;  // 2 ms
  PeriodicTimer timer(kPeriod);
  const int64_t start = MonotonicNowNs() + kPeriod;
  timer.StartAt(start);
  uint64_t skipped = 0;
  for (int k = 0; k < 20; ++k) {
    const auto info = timer.Wait();
    skipped += info.skipped;
    EXPECT_EQ(info.deadline_ns, start + (k + static_cast<int64_t>(skipped)) * kPeriod);
    EXPECT_GE(info.woke_ns, info.deadline_ns);
  }
  EXPECT_EQ(timer.missed_boundaries(), skipped);
}

TEST(PeriodicTimer, OverrunResynchronisesWithoutBurst) {
  constexpr int64_t kPeriod = 1'000'000;  // 1 ms
  PeriodicTimer timer(kPeriod);
  const int64_t start = MonotonicNowNs() + kPeriod;
  timer.StartAt(start);
  (void)timer.Wait();
  // Simulate a 5.5-period overrun of the cycle's work.
  rotorlab::rt::SleepUntilNs(MonotonicNowNs() + 5 * kPeriod + kPeriod / 2);
  const auto info = timer.Wait();
  EXPECT_EQ(timer.overruns(), 1u);
  EXPECT_GE(info.skipped, 5u);
  // The next deadline is in the future and on the original grid: no back-to-back catch-up cycles.
  EXPECT_EQ((info.deadline_ns - start) % kPeriod, 0);
  EXPECT_GE(info.woke_ns, info.deadline_ns);
  const auto next = timer.Wait();
  EXPECT_EQ(next.deadline_ns, info.deadline_ns + kPeriod);
}
