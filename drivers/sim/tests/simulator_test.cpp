#include "simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/plants/trms.hpp"

namespace {
rotorlab::config::Deployment Config(const std::string& extra = "") {
  return rotorlab::config::ParseDeployment("[rig]\nname = \"t\"\ncontroller = \"c\"\n[controllers.c]\nplugin = \"x\"\n" + extra, "t.toml");
}
}  // namespace

TEST(Simulator, StartsAtRestAndStaysThereWithMotorsOff) {
  rotorlab::sim::Simulator sim(Config());
  for (int k = 0; k < 2000; ++k) sim.Advance(1e-3);
  std::array<double, 2> y{};
  sim.Sense(y);
  EXPECT_NEAR(y[1], rotorlab::plants::trms::RestElevation({}), 1e-9);
  EXPECT_EQ(y[0], 0.0);
}

TEST(Simulator, HoldsAndSaturatesCommands) {
  rotorlab::sim::Simulator sim(Config());
  const std::array<double, 2> u{3.0, -0.25};
  sim.ApplyCommand(u, 0);
  EXPECT_EQ(sim.applied_input()[0], 1.0);
  EXPECT_EQ(sim.applied_input()[1], -0.25);
  const std::array<double, 2> bad{NAN, 0.1};
  sim.ApplyCommand(bad, 1);
  EXPECT_EQ(sim.applied_input()[0], 1.0);  // NaN ignored, previous value held
  EXPECT_EQ(sim.applied_input()[1], 0.1);
}

TEST(Simulator, CommandTimeoutAppliesSafeOutput) {
  rotorlab::sim::Simulator sim(Config("[sim]\ncommand_timeout_ms = 50\n"));
  const std::array<double, 2> u{0.6, 0.2};
  sim.ApplyCommand(u, 1'000'000'000);
  EXPECT_FALSE(sim.CheckCommandTimeout(1'040'000'000));
  EXPECT_EQ(sim.applied_input()[0], 0.6);
  EXPECT_TRUE(sim.CheckCommandTimeout(1'060'000'000));
  EXPECT_EQ(sim.applied_input()[0], 0.0);
  EXPECT_EQ(sim.applied_input()[1], 0.0);
  EXPECT_FALSE(sim.CheckCommandTimeout(1'070'000'000));  // fires once
}

TEST(Simulator, StepsSubdivideThePeriod) {
  // 10 ms periods with a 1 ms step must equal 1 ms periods with a 1 ms step, bit for bit.
  rotorlab::sim::Simulator coarse(Config("[sim]\nrate_hz = 100\nstep_s = 0.001\n"));
  rotorlab::sim::Simulator fine(Config());
  const std::array<double, 2> u{0.7, 0.3};
  coarse.ApplyCommand(u, 0);
  fine.ApplyCommand(u, 0);
  for (int k = 0; k < 100; ++k) coarse.Advance(0.01);
  for (int k = 0; k < 1000; ++k) fine.Advance(0.001);
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(coarse.state()[i], fine.state()[i]) << i;
}
