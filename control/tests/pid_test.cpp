#include "rotorlab/control/pid.hpp"

#include <gtest/gtest.h>

#include <cmath>

using rotorlab::control::AntiWindup;
using rotorlab::control::Pid;
using rotorlab::control::PidGains;

namespace {
// First-order plant τẏ = −y + k·u, integrated exactly over dt.
struct FirstOrder {
  double tau = 1.0, k = 1.0, y = 0.0;
  void Step(double u, double dt) { y = k * u + (y - k * u) * std::exp(-dt / tau); }
};
}  // namespace

TEST(Pid, IntegralActionRemovesSteadyStateError) {
  Pid pid(PidGains{.kp = 2.0, .ki = 1.5, .kd = 0.0, .tf_s = 0.01, .u_min = -10, .u_max = 10});
  FirstOrder plant;
  for (int k = 0; k < 20000; ++k) plant.Step(pid.Update(1.0, plant.y, 0.0, 1e-3), 1e-3);
  EXPECT_NEAR(plant.y, 1.0, 1e-6);
}

TEST(Pid, ProportionalOnlyLeavesTheClassicOffset) {
  Pid pid(PidGains{.kp = 4.0, .ki = 0.0, .kd = 0.0, .tf_s = 0.01, .u_min = -10, .u_max = 10});
  FirstOrder plant;
  for (int k = 0; k < 20000; ++k) plant.Step(pid.Update(1.0, plant.y, 0.0, 1e-3), 1e-3);
  EXPECT_NEAR(plant.y, 4.0 / 5.0, 1e-6);  // y = kp/(1+kp) for k = 1
}

TEST(Pid, OutputIsSaturated) {
  Pid pid(PidGains{.kp = 100.0, .ki = 0.0, .kd = 0.0, .tf_s = 0.01, .u_min = -1, .u_max = 1});
  EXPECT_DOUBLE_EQ(pid.Update(1.0, 0.0, 0.0, 1e-3), 1.0);
  EXPECT_DOUBLE_EQ(pid.Update(-1.0, 0.0, 0.0, 1e-3), -1.0);
}

// A step that saturates the output: without anti-windup the integrator winds up during
// saturation and the response overshoots far more than with either anti-windup scheme.
TEST(Pid, AntiWindupLimitsOvershootAfterSaturation) {
  auto overshoot = [](AntiWindup aw) {
    Pid pid(PidGains{.kp = 1.0, .ki = 4.0, .kd = 0.0, .tf_s = 0.01, .u_min = -1.2, .u_max = 1.2, .anti_windup = aw, .tt_s = 0.3});
    FirstOrder plant;
    double peak = 0.0;
    for (int k = 0; k < 30000; ++k) {
      plant.Step(pid.Update(1.0, plant.y, 0.0, 1e-3), 1e-3);
      peak = std::max(peak, plant.y);
    }
    EXPECT_NEAR(plant.y, 1.0, 1e-3);
    return peak - 1.0;
  };
  const double none = overshoot(AntiWindup::kNone);
  const double conditional = overshoot(AntiWindup::kConditional);
  const double back = overshoot(AntiWindup::kBackCalculation);
  EXPECT_GT(none, 0.1);
  EXPECT_LT(conditional, none * 0.7);
  EXPECT_LT(back, none * 0.7);
}

TEST(Pid, ResetIsBumpless) {
  Pid pid(PidGains{.kp = 3.0, .ki = 1.0, .kd = 0.5, .tf_s = 0.02, .u_min = -1, .u_max = 1});
  pid.Reset(0.4, 0.1, 0.37, 0.2);
  const double u = pid.Update(0.4, 0.1, 0.2, 1e-3);
  EXPECT_NEAR(u, 0.37, 1e-3);  // only one step of integration separates it from the seed
}

#include "rotorlab/control/lead_lag.hpp"

TEST(LeadLag, UnitDcGainAndLeadKick) {
  rotorlab::control::LeadLag lead(1.0, 0.1);
  lead.Reset(0.0);
  const double first = lead.Update(1.0, 1e-3);
  EXPECT_GT(first, 5.0);  // high-frequency gain t_lead/t_lag = 10
  double y = first;
  for (int k = 0; k < 5000; ++k) y = lead.Update(1.0, 1e-3);
  EXPECT_NEAR(y, 1.0, 1e-9);
}

// A lead whose zero sits on a first-order lag's pole turns the lag into the faster lead pole.
TEST(LeadLag, CancelsAMatchingLag) {
  rotorlab::control::LeadLag lead(2.0, 0.1);
  lead.Reset(0.0);
  FirstOrder lag{.tau = 2.0, .k = 1.0, .y = 0.0};
  double t63 = -1.0;
  for (int k = 1; k <= 3000; ++k) {
    lag.Step(lead.Update(1.0, 1e-3), 1e-3);
    if (t63 < 0 && lag.y >= 1.0 - std::exp(-1.0)) t63 = k * 1e-3;
  }
  EXPECT_NEAR(t63, 0.1, 0.01);  // the combined response has the 0.1 s time constant
}
