// The quadrotor's thrust stand (docs/models.md §3.6): built by `model = "stand"` with the flight
// model's parameters, its trim an equilibrium, lift and torque the flight model's per-rotor thrust
// and yaw reaction at the same speed, and a stand without its motor lag refused.
#include "rotorlab/plants/quadrotor_stand.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rotorlab/plants/plant_factory.hpp"

using rotorlab::PlantSettings;
using namespace rotorlab::plants::quadrotor;

TEST(ThrustStand, BuiltByModelWithTheQuadrotorsParameters) {
  PlantSettings s{"quadrotor", {{"model", std::string("stand"), 2}}, {{"b", 8.0e-6, 4}}, {{"d", 1.5, 5}}};
  const auto plant = rotorlab::plants::MakePlant("quadrotor", s);
  const auto& built = dynamic_cast<const stand::ThrustStand&>(*plant);
  EXPECT_EQ(built.params().thrust_coeff, 8.0e-6);
  EXPECT_DOUBLE_EQ(built.params().drag_coeff, 9.3e-8 * 1.5);
  EXPECT_EQ(plant->num_states(), 1U);
  EXPECT_EQ(plant->num_inputs(), 1U);
  EXPECT_EQ(plant->num_outputs(), 3U);
  EXPECT_EQ(plant->output_unit(stand::kLiftOut), "N");
  // The default model is still the flight model.
  EXPECT_EQ(rotorlab::plants::MakePlant("quadrotor")->num_states(), static_cast<size_t>(kNumStates));
}

TEST(ThrustStand, TrimIsAnEquilibriumAndReadsTheFlightModelsForces) {
  const QuadParams p;
  const stand::ThrustStand plant(p);
  double x[1], u[1], xdot[1], y[3];
  const double hover = HoverSpeed(p);
  ASSERT_TRUE(plant.Trim(hover, x, u).ok());
  plant.Derivative(x, u, xdot);
  EXPECT_EQ(xdot[0], 0.0);
  plant.Output(x, y);
  EXPECT_EQ(y[stand::kSpeedOut], hover);
  // At hover each rotor carries a quarter of the weight: b Ω_h² = m g / 4.
  EXPECT_NEAR(y[stand::kLiftOut], p.mass_kg * p.gravity_mps2 / 4.0, 1e-12);
  // The flight model's yaw reaction of one rotor alone (rotor 1 spins CW: + d Ω²).
  const double speeds[4] = {hover, 0.0, 0.0, 0.0};
  EXPECT_NEAR(y[stand::kTorqueOut], Mix(speeds, p).yaw_nm, 1e-15);
  EXPECT_FALSE(plant.Trim(p.max_speed_radps + 1.0, x, u).ok());
  EXPECT_FALSE(plant.Trim(-1.0, x, u).ok());
}

TEST(ThrustStand, FollowsItsCommandWithTheMotorLag) {
  const QuadParams p;
  const stand::ThrustStand plant(p);
  double x[1] = {0.0}, xdot[1];
  const double u[1] = {2.0 * p.max_speed_radps};  // saturated to Ω_max
  plant.Derivative(x, u, xdot);
  EXPECT_DOUBLE_EQ(xdot[0], p.max_speed_radps / p.motor_tau_s);
}

TEST(ThrustStand, NeedsTheMotorLag) {
  PlantSettings s{"quadrotor", {{"model", std::string("stand"), 2}}, {{"motor_tau", 0.0, 7}}, {}};
  try {
    (void)rotorlab::plants::MakePlant("quadrotor", s);
    FAIL() << "a stand without a motor lag was built";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("needs the motor lag"), std::string::npos) << e.what();
  }
}
