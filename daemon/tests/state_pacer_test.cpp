#include "rotorlab/daemon/state_pacer.hpp"

#include <gtest/gtest.h>

namespace rotorlab::daemon {
namespace {

constexpr int64_t kMs = 1'000'000;

TEST(StatePacer, BeforeAnyStateItLooksEveryIntervalAtMostFiveMs) {
  StatePacer pacer(10 * kMs);
  EXPECT_FALSE(pacer.ShouldPoll(0));
  EXPECT_EQ(pacer.WakeAtNs(0), StatePacer::kMaxSleepNs);
  StatePacer fast(2 * kMs);
  EXPECT_EQ(fast.WakeAtNs(7), 7 + 2 * kMs);
}

TEST(StatePacer, WakesALeadBeforeTheNextStateAndPollsAroundIt) {
  StatePacer pacer(4 * kMs);  // e.g. decimation 4 at 1 kHz
  pacer.Published(100 * kMs + 8'000);  // pushed 8 µs into its cycle
  const int64_t due = 104 * kMs + 8'000;
  EXPECT_EQ(pacer.DueNs(), due);
  EXPECT_EQ(pacer.WakeAtNs(100 * kMs + 20'000), due - StatePacer::kLeadNs);
  EXPECT_FALSE(pacer.ShouldPoll(due - StatePacer::kLeadNs - 1));
  EXPECT_TRUE(pacer.ShouldPoll(due - StatePacer::kLeadNs));
  EXPECT_TRUE(pacer.ShouldPoll(due + StatePacer::kPollPastDueNs));
  EXPECT_FALSE(pacer.ShouldPoll(due + StatePacer::kPollPastDueNs + 1));
}

TEST(StatePacer, NeverSleepsLongerThanTheRingAllows) {
  StatePacer pacer(1000 * kMs);  // decimation 1000 at 1 kHz: the ring holds 1024 cycles
  pacer.Published(0);
  EXPECT_EQ(pacer.WakeAtNs(1), 1 + StatePacer::kMaxSleepNs);
}

TEST(StatePacer, ALateRecordIsLookedForEveryQuarterMillisecondForOneInterval) {
  StatePacer pacer(10 * kMs);
  pacer.Published(50 * kMs);
  // A stalled cycle (a VM's): the record of 60 ms comes at 62 ms. Past the poll window the thread
  // looks in steps, so it takes the record at most a step late.
  const int64_t past_window = 60 * kMs + StatePacer::kPollPastDueNs + 1;
  EXPECT_FALSE(pacer.ShouldPoll(past_window));
  EXPECT_EQ(pacer.WakeAtNs(past_window), past_window + StatePacer::kLateStepNs);
  EXPECT_EQ(pacer.WakeAtNs(69 * kMs), 69 * kMs + StatePacer::kLateStepNs);
  // A whole interval late: the loop stalled or lost its sensor; every 5 ms until a State comes.
  EXPECT_EQ(pacer.WakeAtNs(70 * kMs + 1), 70 * kMs + 1 + StatePacer::kMaxSleepNs);
  // The late record, when it comes, sets the next due time.
  pacer.Published(62 * kMs);
  EXPECT_EQ(pacer.DueNs(), 72 * kMs);
  EXPECT_EQ(pacer.WakeAtNs(62 * kMs + 10'000), 62 * kMs + 10'000 + StatePacer::kMaxSleepNs);
  EXPECT_EQ(pacer.WakeAtNs(67 * kMs + 10'000), 72 * kMs - StatePacer::kLeadNs);
}

TEST(StatePacer, ShortIntervalsPollAFractionOfTheTime) {
  StatePacer pacer(kMs / 2);  // State at 2 kHz
  pacer.Published(0);
  EXPECT_FALSE(pacer.ShouldPoll(kMs / 2 - kMs / 20 - 1));
  EXPECT_TRUE(pacer.ShouldPoll(kMs / 2 - kMs / 20));
  EXPECT_FALSE(pacer.ShouldPoll(kMs / 2 + kMs / 10 + 1));
  EXPECT_EQ(pacer.WakeAtNs(kMs / 2 + kMs / 10 + 1), kMs / 2 + kMs / 10 + 1 + kMs / 8);
}

}  // namespace
}  // namespace rotorlab::daemon
