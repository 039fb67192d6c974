// The plant factory: names, options, nominal values and scales from a deployment's plant table,
// and the errors a user sees for a bad one.
#include "rotorlab/plants/plant_factory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rotorlab/plants/ce150.hpp"
#include "rotorlab/plants/trms.hpp"
#include "rotorlab/plants/trms_ta.hpp"

using rotorlab::PlantSettings;
using rotorlab::Setting;
using rotorlab::SettingError;
using rotorlab::plants::MakePlant;

namespace {
double ParameterValue(const std::string& plant, const PlantSettings& s, const std::string& name) {
  for (const auto& p : rotorlab::plants::BuildPlant(plant, s).parameters) {
    if (p.name == name) return p.value;
  }
  return NAN;
}
}  // namespace

TEST(PlantFactory, EveryPlantRestsWithItsSafeOutput) {
  for (auto name : rotorlab::plants::KnownPlants()) {
    const auto plant = MakePlant(name);
    std::array<double, 16> x{}, xdot{}, u{};
    x.fill(9.0);
    const std::span<double> xs(x.data(), plant->num_states());
    plant->RestState(xs);
    plant->SafeInput(std::span<double>(u.data(), plant->num_inputs()));
    plant->Derivative(xs, std::span<const double>(u.data(), plant->num_inputs()), std::span<double>(xdot.data(), plant->num_states()));
    for (size_t i = 0; i < plant->num_states(); ++i) EXPECT_NEAR(xdot[i], 0.0, 1e-12) << name << " state " << i;
    EXPECT_EQ(plant->name(), name);
    EXPECT_FALSE(plant->description().empty());
  }
}

TEST(PlantFactory, TrmsModelsAndOptions) {
  EXPECT_EQ(MakePlant("trms")->num_states(), 6u);
  PlantSettings ta{"trms", {{"model", std::string("TA"), 3}}, {}, {}};
  const auto plant = MakePlant("trms", ta);
  EXPECT_EQ(plant->num_states(), 7u);
  EXPECT_EQ(plant->input_max(0), 2.5);
  EXPECT_EQ(plant->input_unit(), "V");
  PlantSettings limited{"trms", {{"input_limit", 0.5, 4}}, {}, {}};
  EXPECT_EQ(MakePlant("trms", limited)->input_max(1), 0.5);
  EXPECT_THROW((void)MakePlant("blimp"), std::invalid_argument);
}

TEST(PlantFactory, NominalValuesThenScales) {
  PlantSettings s{"trms", {}, {{"k_v", 0.01, 7}}, {{"k_v", 1.5, 9}, {"E", 1.1, 10}}};
  EXPECT_DOUBLE_EQ(ParameterValue("trms", s, "k_v"), 0.015);
  EXPECT_DOUBLE_EQ(ParameterValue("trms", s, "E"), 4.90092e-2 * 1.1);
  const auto plant = MakePlant("trms", s);
  const auto& p = dynamic_cast<const rotorlab::plants::trms::TrmsTB&>(*plant).params();
  EXPECT_DOUBLE_EQ(p.k_v, 0.015);
  // The T-A and CE-150 tables have their own names.
  PlantSettings ta{"trms", {{"model", std::string("TA"), 2}}, {}, {{"I1", 2.0, 5}}};
  EXPECT_DOUBLE_EQ(dynamic_cast<const rotorlab::plants::trms_ta::TrmsTA&>(*MakePlant("trms", ta)).params().i1_kgm2, 0.136);
  PlantSettings ce{"ce150", {{"inertia_mode", std::string("reciprocal"), 2}, {"gyro_sign", -1.0, 3}}, {{"tau_g", 0.05, 6}}, {}};
  const auto ce_plant = MakePlant("ce150", ce);  // kept: params() refers into it
  const auto& cp = dynamic_cast<const rotorlab::plants::ce150::Ce150&>(*ce_plant).params();
  EXPECT_TRUE(cp.reciprocal_inertia);
  EXPECT_EQ(cp.gyro_sign, -1.0);
  EXPECT_EQ(cp.tau_g, 0.05);
}

TEST(PlantFactory, BadSettingsNameTheKeyAndLine) {
  auto expect_error = [](const std::string& plant, const PlantSettings& s, const std::string& key, int line, const std::string& text) {
    try {
      (void)MakePlant(plant, s);
      ADD_FAILURE() << "accepted " << key;
    } catch (const SettingError& e) {
      EXPECT_EQ(e.key(), key);
      EXPECT_EQ(e.line(), line);
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  expect_error("trms", {"trms", {{"model", std::string("TC"), 3}}, {}, {}}, "model", 3, "\"TB\", \"TA\"");
  expect_error("trms", {"trms", {{"colour", std::string("red"), 4}}, {}, {}}, "colour", 4, "unknown option");
  // An option of T-B is refused under T-A.
  expect_error("trms", {"trms", {{"model", std::string("TA"), 2}, {"clamp_speeds", true, 5}}, {}, {}}, "clamp_speeds", 5, "unknown option");
  expect_error("trms", {"trms", {}, {{"k_x", 1.0, 6}}, {}}, "nominal.k_x", 6, "known: l_m, l_t, k_v");
  expect_error("trms", {"trms", {}, {}, {{"k_v", -1.0, 7}}}, "scale.k_v", 7, "> 0");
  expect_error("trms", {"trms", {}, {{"k_v", true, 8}}, {}}, "nominal.k_v", 8, "expected a number");
  expect_error("trms", {"trms", {{"input_limit", 3.0, 9}}, {}, {}}, "input_limit", 9, "expected a value in");
  expect_error("ce150", {"ce150", {{"gyro_sign", 0.5, 2}}, {}, {}}, "gyro_sign", 2, "+1");
  expect_error("quadrotor", {"quadrotor", {}, {{"motor_tau", -0.1, 3}}, {}}, "nominal.motor_tau", 3, ">= 0");
}

// Thesis eq. 2.16: the CE-150 linearized at its trim, unsaturated and without stops.
TEST(PlantFactory, TheCe150LinearizedAtATrimIsItsJacobianThere) {
  const PlantSettings linear{"ce150", {{"model", std::string("linearized"), 3}, {"linearize_at", 0.5, 4}}, {}, {}};
  const auto built = rotorlab::plants::BuildPlant("ce150", linear);
  const auto& plant = *built.plant;
  const auto nonlinear = MakePlant("ce150");
  EXPECT_NE(plant.description().find("linearized"), std::string::npos);
  EXPECT_TRUE(plant.stops().empty());
  EXPECT_EQ(plant.input_max(0), 1e3);
  std::array<double, 8> x{}, f_lin{}, f_nl{};
  std::array<double, 2> u{};
  ASSERT_TRUE(nonlinear->Trim(0.5, x, u).ok());
  plant.Derivative(x, u, f_lin);
  for (double v : f_lin) EXPECT_NEAR(v, 0.0, 1e-9);  // the trim is its equilibrium
  // Near the trim the two agree to first order (the nonlinear model's own Jacobian convention:
  // no Coulomb terms).
  std::array<double, 2> du{u[0] + 1e-4, u[1] - 1e-4};
  plant.Evaluate(x, du, {}, f_lin, rotorlab::plants::kSimulation);
  nonlinear->Evaluate(x, du, {}, f_nl, rotorlab::plants::kJacobian);
  for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(f_lin[i], f_nl[i], 1e-7) << i;
  // Far from it nothing saturates: twice the step, twice the derivative.
  std::array<double, 2> big{u[0] + 1.5, u[1]}, bigger{u[0] + 3.0, u[1]};
  std::array<double, 8> f_big{}, f_bigger{};
  plant.Derivative(x, big, f_big);
  plant.Derivative(x, bigger, f_bigger);
  for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(f_bigger[i], 2 * f_big[i], 1e-9 * (1 + std::abs(f_big[i]))) << i;
  EXPECT_THROW(rotorlab::plants::BuildPlant("ce150", PlantSettings{"ce150", {{"model", std::string("linear"), 3}}, {}, {}}), SettingError);
}
