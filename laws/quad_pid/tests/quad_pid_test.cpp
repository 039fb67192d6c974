// The quadrotor PID of docs/models.md §4.4 on the nonlinear OS4 model (ZOH at 200 Hz, RK4 at 1 ms):
// take-off to 0.4 m (thesis Fig. 6.5: "errors decay; altitude converges slowly (≈ 8 s) with
// oscillation"), attitude recovery, rejection of roll and pitch pushes (Fig. 6.7), and the
// bumpless start when airborne.
#include "quad_pid_law.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "rotorlab/control/integrators.hpp"

using rotorlab::laws::QuadPidConfig;
using rotorlab::laws::QuadPidLaw;
namespace quad = rotorlab::plants::quadrotor;

namespace {
struct Flight {
  std::vector<std::array<double, 16>> x;
  double settle_z_s = 0, peak_z = -1e9;
};

// `pushes`: (start, duration, axis 0 = roll / 1 = pitch, torque) disturbances.
Flight Fly(const quad::Quadrotor& plant, std::array<double, 16> x, QuadPidLaw::Outputs r, double seconds,
           std::vector<std::array<double, 4>> pushes = {}, const QuadPidConfig& config = {}) {
  QuadPidLaw law{config};
  Flight f;
  std::array<double, 4> u{};
  QuadPidLaw::Outputs y{};
  for (size_t i = 0; i < 6; ++i) y[i] = x[i];
  law.Activate(y, r, u);
  const int periods = static_cast<int>(seconds * 200);
  for (int k = 0; k < periods; ++k) {
    for (size_t i = 0; i < 6; ++i) y[i] = x[i];
    u = law.Update(y, r, 0.005);
    for (int s = 0; s < 5; ++s) {
      const double t = k * 0.005 + s * 0.001;
      std::array<double, 3> d{};
      for (const auto& p : pushes) {
        if (t >= p[0] && t < p[0] + p[1]) d[static_cast<size_t>(p[2])] += p[3];
      }
      auto fx = [&](std::span<const double> xv, std::span<const double> uv, std::span<double> xdot) noexcept {
        plant.Evaluate(xv, uv, d, xdot, rotorlab::plants::kSimulation);
      };
      rotorlab::control::Rk4Step(fx, std::span<double>(x.data(), 16), std::span<const double>(u.data(), 4), 0.001);
    }
    f.x.push_back(x);
    f.peak_z = std::max(f.peak_z, x[quad::kZ]);
    if (std::abs(x[quad::kZ] - r[2]) > 0.02 * r[2]) f.settle_z_s = (k + 1) * 0.005;
  }
  return f;
}
}  // namespace

TEST(QuadPid, TakesOffToTheReferenceAltitude) {
  const quad::Quadrotor plant;
  std::array<double, 16> x{};
  plant.RestState(std::span<double>(x.data(), 16));
  const Flight f = Fly(plant, x, {0, 0, 0.4, 0, 0, 0}, 40.0);
  const auto& end = f.x.back();
  std::printf("quad_pid to z = 0.4 m from the ground: peak %.3f m (overshoot %.0f %%), within 2 %% after %.1f s (thesis: slow, ~8 s, with "
              "oscillation; spec §4.4 poles -0.337 +- 2.683j, -0.060: ~10 s)\n",
              f.peak_z, 100 * (f.peak_z - 0.4) / 0.4, f.settle_z_s);
  EXPECT_NEAR(end[quad::kZ], 0.4, 0.01);
  EXPECT_NEAR(end[quad::kZRate], 0.0, 0.01);
  EXPECT_GT(f.peak_z, 0.4);  // oscillatory, as the thesis reports
  EXPECT_LT(f.settle_z_s, 35.0);
  for (size_t i : {quad::kRoll, quad::kPitch, quad::kYaw}) EXPECT_NEAR(end[i], 0.0, 1e-3);
}

TEST(QuadPid, RecoversFromATiltedStart) {
  const quad::Quadrotor plant;
  std::array<double, 16> x{};
  std::array<double, 4> u{};
  ASSERT_TRUE(plant.Trim(0.4, std::span<double>(x.data(), 16), u).ok());
  x[quad::kRoll] = 0.2;
  x[quad::kYaw] = -0.1;
  const Flight f = Fly(plant, x, {0, 0, 0.4, 0, 0, 0}, 8.0);
  EXPECT_LT(std::abs(f.x.back()[quad::kRoll]), 0.01);
  EXPECT_LT(std::abs(f.x.back()[quad::kYaw]), 0.01);
  EXPECT_LT(std::abs(f.x.back()[quad::kPitch]), 0.01);
}

// Manual pushes like Fig. 6.7 from a steady hover: roll at 2 s, pitch at 12 s, 0.05 N·m for 0.2 s.
// With ideal motors (the thesis' model) the thesis gains reject them; with the ESC/motor lag of
// τ_m = 30 ms [ASSUMPTION, docs/models.md §3.5] the thesis' yaw gains (kd_ψ/I_z = 200 s⁻¹) are too fast
// for the lag and the yaw loop limit-cycles once excited, taking the altitude with it; yaw gains a
// tenth of the thesis' (config/quad-pid.toml) are stable with the lag.
namespace {
struct PushResult {
  double roll_peak, pitch_peak, z_dev, roll_after, pitch_after, z_end;
};
PushResult Pushes(double motor_tau_s, const QuadPidConfig& config) {
  quad::QuadParams qp;
  qp.motor_tau_s = motor_tau_s;
  const quad::Quadrotor plant(qp);
  std::array<double, 16> x{};
  std::array<double, 4> u{};
  EXPECT_TRUE(plant.Trim(0.4, std::span<double>(x.data(), 16), u).ok());
  const Flight f = Fly(plant, x, {0, 0, 0.4, 0, 0, 0}, 30.0, {{2.0, 0.2, 0, 0.05}, {12.0, 0.2, 1, -0.05}}, config);
  PushResult r{};
  for (size_t k = 400; k < 2400; ++k) r.roll_peak = std::max(r.roll_peak, std::abs(f.x[k][quad::kRoll]));
  for (size_t k = 2400; k < 4400; ++k) r.pitch_peak = std::max(r.pitch_peak, std::abs(f.x[k][quad::kPitch]));
  for (const auto& s : f.x) r.z_dev = std::max(r.z_dev, std::abs(s[quad::kZ] - 0.4));
  r.roll_after = f.x[999][quad::kRoll];
  r.pitch_after = f.x[2999][quad::kPitch];
  r.z_end = f.x.back()[quad::kZ];
  std::printf("tau_m %.3f s, yaw gains (%.2f, %.2f, %.2f): roll peak %.3f, pitch peak %.3f rad; 3 s later %.4f, %.4f rad; altitude deviation "
              "at most %.3f m, end %.3f m\n",
              motor_tau_s, config.kp[3], config.ki[3], config.kd[3], r.roll_peak, r.pitch_peak, r.roll_after, r.pitch_after, r.z_dev, r.z_end);
  return r;
}
QuadPidConfig TenthYaw() {
  QuadPidConfig c;
  c.kp[3] = 0.3;
  c.ki[3] = 0.05;
  c.kd[3] = 0.15;
  return c;
}
}  // namespace

TEST(QuadPid, ThesisGainsRejectPushesWithIdealMotors) {
  const PushResult r = Pushes(0.0, {});
  EXPECT_GT(r.roll_peak, 0.005);  // the push was felt...
  EXPECT_LT(r.roll_peak, 0.1);
  EXPECT_LT(r.pitch_peak, 0.1);
  EXPECT_LT(std::abs(r.roll_after), 0.005);  // ... and rejected
  EXPECT_LT(std::abs(r.pitch_after), 0.005);
  EXPECT_LT(r.z_dev, 0.05);  // altitude held
}

TEST(QuadPid, ThesisYawGainsLimitCycleWithTheMotorLagATenthDoesNot) {
  const PushResult thesis = Pushes(0.03, {});
  EXPECT_GT(thesis.z_dev, 0.5) << "the thesis gains were expected to lose the altitude once the yaw loop is excited";
  const PushResult tuned = Pushes(0.03, TenthYaw());
  EXPECT_LT(tuned.roll_peak, 0.1);
  EXPECT_LT(tuned.pitch_peak, 0.1);
  EXPECT_LT(std::abs(tuned.roll_after), 0.005);
  EXPECT_LT(std::abs(tuned.pitch_after), 0.005);
  EXPECT_LT(tuned.z_dev, 0.05);
}

TEST(QuadPid, BumplessWhenAirborne) {
  const QuadPidConfig cfg;
  QuadPidLaw law(cfg);
  const double hover = quad::HoverSpeed(cfg.vehicle);
  const QuadPidLaw::Speeds last{hover + 5, hover - 3, hover + 2, hover - 1};
  const QuadPidLaw::Outputs y{0, 0, 0.39, 0.01, -0.02, 0.0};
  const QuadPidLaw::Outputs r{0, 0, 0.4, 0, 0, 0};
  law.Activate(y, r, last);
  const auto u = law.Update(y, r, 0.005);
  for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(u[i], last[i], 0.05) << i;  // rad/s
}

// The measurement low-passes (`filter`): a 1 mrad yaw step at hover reaches the rotors spread over
// several updates, and 0 keeps the thesis' law (the first update takes the whole kick).
TEST(QuadPid, TheYawFilterSpreadsAMeasurementStepOverUpdates) {
  auto largest_step = [](double yaw_filter_s) {
    QuadPidConfig c;
    c.filter_s = {0.0, 0.0, 0.0, yaw_filter_s};
    QuadPidLaw law{c};
    const double hover = rotorlab::plants::quadrotor::HoverSpeed(c.vehicle);
    const QuadPidLaw::Outputs r{0, 0, 0.5, 0, 0, 0};
    law.Activate({0, 0, 0.5, 0, 0, 0}, r, {hover, hover, hover, hover});
    auto last = law.Update({0, 0, 0.5, 0, 0, 0}, r, 0.005);
    double largest = 0.0;
    for (int k = 0; k < 40; ++k) {
      const auto u = law.Update({0, 0, 0.5, 0, 0, 0.001}, r, 0.005);
      for (size_t i = 0; i < 4; ++i) largest = std::max(largest, std::abs(u[i] - last[i]));
      last = u;
    }
    return largest;
  };
  const double raw = largest_step(0.0), filtered = largest_step(0.03);
  std::printf("1 mrad yaw step: largest rotor step per update %.2f rad/s unfiltered, %.2f with a 30 ms filter\n", raw, filtered);
  EXPECT_GT(raw, 0.0);
  EXPECT_LT(filtered, 0.5 * raw);
}
