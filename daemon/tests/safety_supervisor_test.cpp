// The safety supervisor's judgement, cycle by cycle, without processes: what latches, what only
// gives the safe output, what a reset clears and what it refuses.
#include "rotorlab/daemon/safety_supervisor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace rotorlab::daemon {
namespace {

using Verdict = SafetySupervisor::SensorVerdict;
constexpr int64_t kMs = 1'000'000;

SafetyLimits Limits() {
  SafetyLimits l;
  l.n_y = 2;
  l.y_min[0] = -1.0;
  l.y_max[0] = 1.0;
  l.rate_max[1] = 5.0;  // rad/s on output 1
  l.stale_gap_ns = 50 * kMs;
  l.stale_fault_ns = 250 * kMs;
  l.budget_strikes = 3;
  return l;
}

TEST(SafetySupervisor, WaitsThenJudgesStalenessByAgeAndLatchesOnlyBeyondTheFaultLimit) {
  SafetySupervisor s(Limits());
  const double y[2] = {0.1, 0.2};
  EXPECT_EQ(s.CheckSensor(1, false, false, 0, y, 0), Verdict::kWaiting);
  EXPECT_EQ(s.CheckSensor(2, true, true, 0, y, 1 * kMs), Verdict::kOk);
  // Repeated values are not staleness: the same y, a fresh sequence number.
  EXPECT_EQ(s.CheckSensor(3, true, true, 0, y, 2 * kMs), Verdict::kOk);
  EXPECT_EQ(s.CheckSensor(4, true, false, 40 * kMs, y, 2 * kMs), Verdict::kOk) << "within the sensor timeout";
  EXPECT_EQ(s.CheckSensor(5, true, false, 60 * kMs, y, 2 * kMs), Verdict::kStale) << "a gap: safe output, not latched";
  EXPECT_FALSE(s.latched());
  EXPECT_EQ(s.CheckSensor(6, true, true, 0, y, 70 * kMs), Verdict::kOk) << "a gap recovers by itself";
  EXPECT_EQ(s.CheckSensor(300, true, false, 251 * kMs, y, 70 * kMs), Verdict::kFault);
  ASSERT_TRUE(s.latched());
  EXPECT_EQ(s.latched_fault().fault, Fault::kSensorStale);
  EXPECT_EQ(s.latched_fault().cycle, 300U);
  EXPECT_NEAR(s.latched_fault().value, 251.0, 1e-9);
  EXPECT_EQ(s.CheckSensor(301, true, true, 0, y, 400 * kMs), Verdict::kFault) << "fresh again, still latched";
  EXPECT_EQ(s.Reset(false), Fault::kSensorStale) << "refused while the sensor is not fresh";
  EXPECT_EQ(s.Reset(true), Fault::kNone);
  EXPECT_FALSE(s.latched());
  EXPECT_EQ(s.CheckSensor(302, true, true, 0, y, 401 * kMs), Verdict::kOk);
  EXPECT_EQ(s.faults_latched(), 1U);
}

TEST(SafetySupervisor, ANonFiniteReadingLatchesAtOnceAndResetWaitsForAFiniteOne) {
  SafetySupervisor s(Limits());
  const double good[2] = {0.1, 0.2}, bad[2] = {0.1, NAN};
  ASSERT_EQ(s.CheckSensor(1, true, true, 0, good, 1 * kMs), Verdict::kOk);
  EXPECT_EQ(s.CheckSensor(2, true, true, 0, bad, 2 * kMs), Verdict::kFault);
  EXPECT_EQ(s.latched_fault().fault, Fault::kSensorInvalid);
  EXPECT_EQ(s.latched_fault().channel, 1);
  EXPECT_EQ(s.Reset(true), Fault::kSensorInvalid);
  (void)s.CheckSensor(3, true, true, 0, good, 3 * kMs);
  EXPECT_EQ(s.Reset(true), Fault::kNone);
}

TEST(SafetySupervisor, EnvelopeAndRateBreachesAreReportedForTheExecutiveToJudge) {
  SafetyLimits limits = Limits();
  limits.rate_window_ns = 1 * kMs;  // rates between consecutive samples, as before the window
  SafetySupervisor s(limits);
  const double inside[2] = {0.9, 0.0}, outside[2] = {1.2, 0.0};
  ASSERT_EQ(s.CheckSensor(1, true, true, 0, inside, 1 * kMs), Verdict::kOk);
  EXPECT_EQ(s.breach().fault, Fault::kNone);
  EXPECT_EQ(s.CheckSensor(2, true, true, 0, outside, 2 * kMs), Verdict::kOk) << "not latched here: a rollback window may take it";
  EXPECT_EQ(s.breach().fault, Fault::kEnvelope);
  EXPECT_EQ(s.breach().channel, 0);
  EXPECT_DOUBLE_EQ(s.breach().limit, 1.0);
  s.Latch(s.breach());  // what the executive does outside a window
  EXPECT_EQ(s.Reset(true), Fault::kEnvelope) << "refused while the output is outside";
  (void)s.CheckSensor(3, true, true, 0, inside, 3 * kMs);
  EXPECT_EQ(s.Reset(true), Fault::kNone);

  // 0.01 rad in 1 ms is 10 rad/s > 5 rad/s on output 1; 0.004 rad in 1 ms is within.
  const double a[2] = {0.0, 0.100}, b[2] = {0.0, 0.104}, c[2] = {0.0, 0.114};
  (void)s.CheckSensor(4, true, true, 0, a, 10 * kMs);
  (void)s.CheckSensor(5, true, true, 0, b, 11 * kMs);
  EXPECT_EQ(s.breach().fault, Fault::kNone);
  (void)s.CheckSensor(6, true, true, 0, c, 12 * kMs);
  EXPECT_EQ(s.breach().fault, Fault::kRate);
  EXPECT_NEAR(s.breach().value, 10.0, 1e-6);
}

// The rate window: white noise of 3 mrad on a 1 kHz encoder differs by ~4 rad/s between samples
// (a speed no TRMS beam reaches) but by ~0.2 rad/s over 20 ms; a real jump shows over any window.
TEST(SafetySupervisor, ARateIsJudgedOverTheWindowSoNoiseIsNotASpeedButAJumpIs) {
  SafetyLimits limits = Limits();
  limits.rate_window_ns = 20 * kMs;
  SafetySupervisor s(limits);
  uint64_t state = 12345;
  auto noise = [&state] {  // a uniform ±5.2 mrad (σ 3 mrad), deterministic
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * 2.0 * 0.0052;
  };
  double worst_consecutive = 0.0, prev = 0.0;
  for (int k = 1; k <= 5000; ++k) {
    const double y[2] = {0.0, 0.2 + noise()};
    if (k > 1) worst_consecutive = std::max(worst_consecutive, std::abs(y[1] - prev) / 1e-3);
    prev = y[1];
    (void)s.CheckSensor(static_cast<uint64_t>(k), true, true, 0, y, k * kMs);
    ASSERT_EQ(s.breach().fault, Fault::kNone) << "cycle " << k << ": noise judged as a speed";
  }
  EXPECT_GT(worst_consecutive, 5.0) << "the noise must be fast between samples, or this test shows nothing";
  // An encoder jump of 0.2 rad (0.2 / 20 ms = 10 rad/s > 5) is seen in the cycle it happens...
  const double jumped[2] = {0.0, 0.4};
  (void)s.CheckSensor(5001, true, true, 0, jumped, 5001 * kMs);
  EXPECT_EQ(s.breach().fault, Fault::kRate);
  EXPECT_EQ(s.breach().channel, 1);
  EXPECT_NEAR(s.breach().value, 0.2 / 0.020, 0.6);
  // ...and a steady 4 rad/s motion, under the bound, never is.
  SafetySupervisor moving(limits);
  for (int k = 1; k <= 500; ++k) {
    const double y[2] = {0.0, 4.0 * 1e-3 * k + noise()};
    (void)moving.CheckSensor(static_cast<uint64_t>(k), true, true, 0, y, k * kMs);
    ASSERT_EQ(moving.breach().fault, Fault::kNone) << "cycle " << k;
  }
}

// At 20 kHz, 64 samples span 3.2 ms: the rate is then judged over the oldest kept, not skipped.
TEST(SafetySupervisor, AWindowLongerThanTheHistoryIsJudgedOverTheOldestSampleKept) {
  SafetyLimits limits = Limits();
  limits.rate_window_ns = 20 * kMs;
  SafetySupervisor s(limits);
  constexpr int64_t kPeriodNs = 50'000;
  for (int k = 1; k <= static_cast<int>(kRateHistory); ++k) {
    const double y[2] = {0.0, 0.0};
    (void)s.CheckSensor(static_cast<uint64_t>(k), true, true, 0, y, k * kPeriodNs);
  }
  const double jumped[2] = {0.0, 0.1};  // 0.1 rad over 64 × 50 µs = 31 rad/s
  (void)s.CheckSensor(kRateHistory + 1, true, true, 0, jumped, (kRateHistory + 1) * kPeriodNs);
  EXPECT_EQ(s.breach().fault, Fault::kRate);
  EXPECT_NEAR(s.breach().value, 0.1 / (kRateHistory * 50e-6), 1e-6);
}

TEST(SafetySupervisor, BudgetOverrunsLatchOnlyInARow) {
  SafetySupervisor s(Limits());
  EXPECT_FALSE(s.CountBudget(1, true, 1500, 1000));
  EXPECT_FALSE(s.CountBudget(2, true, 1500, 1000));
  EXPECT_FALSE(s.CountBudget(3, false, 0, 0)) << "a good cycle clears the count";
  EXPECT_FALSE(s.CountBudget(4, true, 1500, 1000));
  EXPECT_FALSE(s.CountBudget(5, true, 1500, 1000));
  EXPECT_TRUE(s.CountBudget(6, true, 1600, 1000));
  EXPECT_EQ(s.latched_fault().fault, Fault::kTimeBudget);
  EXPECT_EQ(s.latched_fault().cycle, 6U);
  EXPECT_NE(Describe(s.latched_fault()).find("time_budget: the controller took 1600.0 us, over its 1000.0 us budget, 3 cycles in a row at cycle 6"),
            std::string::npos)
      << Describe(s.latched_fault());
}

TEST(SafetySupervisor, TheFirstFaultStaysLatched) {
  SafetySupervisor s(Limits());
  s.Latch({Fault::kControllerCrash, 10, -1, 11, 0});
  s.Latch({Fault::kNonFiniteOutput, 11, 0, NAN, 0});
  EXPECT_EQ(s.latched_fault().fault, Fault::kControllerCrash);
  EXPECT_EQ(s.faults_latched(), 1U);
  EXPECT_NE(Describe(s.latched_fault()).find("signal 11"), std::string::npos);
  for (int f = 0; f <= static_cast<int>(Fault::kControllerHang); ++f) {
    EXPECT_EQ(std::string(FaultName(static_cast<Fault>(f))).empty(), f == 0) << f;
  }
}

}  // namespace
}  // namespace rotorlab::daemon
