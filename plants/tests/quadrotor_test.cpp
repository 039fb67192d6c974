// Quadrotor pinned to docs/models.md §3: hover speed, the mixing and its inverse, hover as an
// equilibrium, rotor-speed limits, motor lag, and the sign conventions of §3.1.
#include "rotorlab/plants/quadrotor.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rotorlab/control/integrators.hpp"
#include "rotorlab/plants/linearize.hpp"

using namespace rotorlab::plants::quadrotor;

TEST(Quadrotor, HoverNumbers) {
  const QuadParams p;
  EXPECT_NEAR(p.mass_kg * p.gravity_mps2, 6.664, 1e-9);
  EXPECT_NEAR(HoverSpeed(p), 491.4, 0.05);
  EXPECT_NEAR(HoverSpeed(p) * 60.0 / (2.0 * M_PI), 4692.0, 1.0);  // rpm
  EXPECT_NEAR(p.thrust_coeff * p.max_speed_radps * p.max_speed_radps, 10.28, 0.005);  // N per rotor at Ω_max
  EXPECT_NEAR(HoverSpeed(p) / p.max_speed_radps, 0.40, 0.005);
  EXPECT_NEAR(p.drag_coeff * HoverSpeed(p) * HoverSpeed(p), 0.0225, 5e-5);  // hover drag torque per rotor
}

TEST(Quadrotor, InverseMixingInvertsMixing) {
  const QuadParams p;
  const std::array<double, 4> speeds{480.0, 510.0, 495.0, 470.0};
  const Wrench w = Mix(speeds, p);
  EXPECT_NEAR(w.yaw_nm, p.drag_coeff * (480.0 * 480 - 510.0 * 510 + 495.0 * 495 - 470.0 * 470), 1e-12);  // D14: d, not b
  std::array<double, 4> back{};
  EXPECT_FALSE(InverseMix(w, back, p));
  for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(back[i], speeds[i], 1e-9);
  // Infeasible wrenches are clipped per rotor to [0, Ω_max].
  EXPECT_TRUE(InverseMix({0.0, 5.0, 0.0, 0.0}, back, p));
  EXPECT_EQ(back[3], 0.0);
  EXPECT_GT(back[1], 0.0);
  EXPECT_TRUE(InverseMix({1000.0, 0.0, 0.0, 0.0}, back, p));
  for (double v : back) EXPECT_EQ(v, p.max_speed_radps);
}

TEST(Quadrotor, HoverIsAnEquilibrium) {
  const Quadrotor plant;
  std::array<double, kNumStates> x{}, xdot{};
  std::array<double, kNumRotors> u{};
  ASSERT_TRUE(plant.Trim(0.4, x, u).ok());
  EXPECT_EQ(x[kZ], 0.4);
  plant.Derivative(x, u, xdot);
  for (double v : xdot) EXPECT_NEAR(v, 0.0, 1e-12);
}

TEST(Quadrotor, SignConventions) {
  const Quadrotor plant;
  std::array<double, kNumStates> x{}, xdot{};
  std::array<double, kNumRotors> u{};
  ASSERT_TRUE(plant.Trim(1.0, x, u).ok());
  auto accel = [&](std::array<double, kNumRotors> cmd, size_t index) {
    for (size_t i = 0; i < kNumRotors; ++i) x[kW1 + i] = cmd[i];
    plant.Derivative(x, cmd, xdot);
    return xdot[index];
  };
  const double h = u[0];
  EXPECT_GT(accel({h, h + 10, h, h - 10}, kRollRate), 0.0);   // roll torque l (T2 − T4)
  EXPECT_GT(accel({h - 10, h, h + 10, h}, kPitchRate), 0.0);  // pitch torque l (T3 − T1)
  EXPECT_GT(accel({h + 10, h - 10, h + 10, h - 10}, kYawRate), 0.0);  // CW rotors 1, 3 spin the body CCW
  EXPECT_GT(accel({h + 10, h + 10, h + 10, h + 10}, kZRate), 0.0);
  // A pitched-up (θ > 0) quadrotor accelerates along +x (6.1a).
  x[kPitch] = 0.1;
  EXPECT_GT(accel({h, h, h, h}, kXRate), 0.0);
}

TEST(Quadrotor, MotorLagAndSpeedLimits) {
  const Quadrotor plant;
  auto f = [&plant](std::span<const double> x, std::span<const double> u, std::span<double> xdot) noexcept { plant.Derivative(x, u, xdot); };
  std::array<double, kNumStates> x{};
  plant.RestState(x);
  const std::array<double, kNumRotors> cmd{5000.0, 600.0, 600.0, 600.0};  // rotor 1 beyond Ω_max
  for (int k = 0; k < 30; ++k) rotorlab::control::Rk4Step(f, std::span<double>(x), cmd, 1e-3);  // one τ_m
  EXPECT_NEAR(x[kW2], 600.0 * (1.0 - std::exp(-1.0)), 0.5);
  for (int k = 0; k < 500; ++k) rotorlab::control::Rk4Step(f, std::span<double>(x), cmd, 1e-3);
  EXPECT_NEAR(x[kW1], QuadParams{}.max_speed_radps, 1e-3);
}

// With the motors off it rests on the floor; without the ground model it falls freely.
TEST(Quadrotor, GroundContact) {
  const Quadrotor plant;
  auto f = [&plant](std::span<const double> x, std::span<const double> u, std::span<double> xdot) noexcept { plant.Derivative(x, u, xdot); };
  std::array<double, kNumStates> x{};
  plant.RestState(x);
  std::array<double, kNumStates> xdot{};
  plant.Derivative(x, std::array<double, 4>{}, xdot);
  for (double v : xdot) EXPECT_NEAR(v, 0.0, 1e-12);
  x[kZ] = 0.2;  // dropped from 20 cm
  for (int k = 0; k < 3000; ++k) rotorlab::control::Rk4Step(f, std::span<double>(x), std::array<double, 4>{}, 1e-3);
  EXPECT_NEAR(x[kZ], -0.68 * 9.8 / 1000.0, 1e-4);
  QuadParams no_ground;
  no_ground.ground = false;
  const Quadrotor falling(no_ground);
  std::array<double, kNumStates> y{};
  falling.RestState(y);
  falling.Derivative(y, std::array<double, 4>{}, xdot);
  EXPECT_NEAR(xdot[kZRate], -9.8, 1e-12);
}

TEST(Quadrotor, LinearizationAtHover) {
  const Quadrotor plant;
  std::array<double, kNumStates> x{};
  std::array<double, kNumRotors> u{};
  ASSERT_TRUE(plant.Trim(0.4, x, u).ok());
  const auto ss = rotorlab::plants::Linearize(plant, Eigen::Map<Eigen::VectorXd>(x.data(), kNumStates),
                                             Eigen::Map<Eigen::VectorXd>(u.data(), kNumRotors));
  const QuadParams p;
  // ∂z̈/∂Ω_i = 2 b Ω_h / m; ∂ẍ/∂θ = g; ∂ÿ/∂φ = −g (6.1a–b at hover).
  EXPECT_NEAR(ss.A(kZRate, kW1), 2.0 * p.thrust_coeff * HoverSpeed(p) / p.mass_kg, 1e-6);
  EXPECT_NEAR(ss.A(kXRate, kPitch), p.gravity_mps2, 1e-6);
  EXPECT_NEAR(ss.A(kYRate, kRoll), -p.gravity_mps2, 1e-6);
  EXPECT_NEAR(ss.A(kW1, kW1), -1.0 / p.motor_tau_s, 1e-6);
  EXPECT_NEAR(ss.B(kW1, 0), 1.0 / p.motor_tau_s, 1e-6);
  EXPECT_EQ(ss.C.rows(), 6);
}

// PlaceAt: the pose where the outputs say, at rest; the rotors as they were.
TEST(Quadrotor, PlaceAtSetsThePoseAtRest) {
  const Quadrotor plant(QuadParams{});
  std::array<double, kNumStates> x{};
  x[kXRate] = 1.0;
  x[kW1] = 600.0;
  const std::array<double, kNumOutputs> want{0.5, -0.2, 1.0, 0.05, -0.05, 0.3};
  plant.PlaceAt(want, x);
  std::array<double, kNumOutputs> y{};
  plant.Output(x, y);
  for (size_t i = 0; i < kNumOutputs; ++i) EXPECT_NEAR(y[i], want[i], 1e-15) << i;
  EXPECT_EQ(x[kXRate], 0.0);
  EXPECT_EQ(x[kW1], 600.0);
}
