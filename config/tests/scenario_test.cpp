#include "rotorlab/config/scenario.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>
#include <unistd.h>

#include "config_error_of.hpp"
#include "rotorlab/config/deployment.hpp"

using rotorlab::config::ConfigError;
using rotorlab::config::SimMode;
using rotorlab::config::Timing;
using rotorlab::config::ParseDeployment;
using rotorlab::config::ParseScenario;

namespace {

constexpr std::array<std::string_view, 2> kTrmsOutputs{"az", "el"};

// A scenario next to the shipped TRMS LQG deployment (config/trms-lqg.toml).
std::string ScenarioPath() { return std::string(ROTORLAB_SOURCE_DIR) + "/experiments/test.toml"; }

ConfigError ErrorOf(const std::string& text) {
  return rotorlab::config::testing::ConfigErrorOf(
      [&] { (void)rotorlab::config::ExperimentDeployment(ParseScenario(text, ScenarioPath()), kTrmsOutputs, "exp"); }, text);
}

const char* kHead = R"([experiment]
config = "../config/trms-lqg.toml"
duration_s = 30
)";

}  // namespace

TEST(Scenario, EveryTableReachesTheDerivedDeployment) {
  const auto s = ParseScenario(std::string(kHead) + R"(controller = "lqg"
seed = 7
title = "Fig. 3.1"
[[reference]]
t = 10.0
value = [0.2, -0.2]
ramp_s = 1.0
[[reference]]
t = 0
value = [0.5, 0.5]
[noise]
sigma = [0.01, 0.02]
[plant.scale]
k_v = 1.2
[controller.params]
integral = false
[[disturbance]]
t = 5
duration_s = 0.2
channel = "el_torque_nm"
value = 0.05
[[swap]]
t = 20
controller = "pid"
)", ScenarioPath());
  EXPECT_EQ(s.title, "Fig. 3.1");
  EXPECT_EQ(s.config_path, std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-lqg.toml");
  ASSERT_EQ(s.references.size(), 2U);
  EXPECT_DOUBLE_EQ(s.references[0].t_s, 0.0);  // sorted

  const std::string text = rotorlab::config::ExperimentDeployment(s, kTrmsOutputs, "exp-1");
  const auto d = ParseDeployment(text, "derived.toml");
  EXPECT_EQ(d.rig.name, "exp-1");
  EXPECT_EQ(d.executive.timing, Timing::kLockstep);
  EXPECT_EQ(d.sim.mode, SimMode::kLockstep);
  EXPECT_EQ(d.sim.seed, 7U);
  EXPECT_EQ(d.telemetry.state_decimation, 1);
  EXPECT_TRUE(d.rt.allow_non_rt);
  EXPECT_EQ(d.rt.priority, 0) << "an experiment never takes SCHED_FIFO from a live rig";
  EXPECT_EQ(d.rt.cpu, -1);
  ASSERT_EQ(d.rig.reference.size(), 2U);
  EXPECT_DOUBLE_EQ(d.rig.reference[0], 0.5);
  ASSERT_EQ(d.sim.sensors.size(), 2U);
  EXPECT_DOUBLE_EQ(d.sim.sensors[1].noise_std, 0.02);
  ASSERT_EQ(d.sim.disturbances.size(), 1U);
  EXPECT_EQ(d.sim.disturbances[0].input, "el_torque_nm");
  // [plant.scale] is the simulated rig's truth: only the simulator's plant table has it.
  EXPECT_TRUE(d.plant.scale.empty());
  ASSERT_EQ(d.sim.truth_scale.size(), 1U);
  EXPECT_DOUBLE_EQ(std::get<double>(d.sim.truth_scale[0].value), 1.2);
  EXPECT_DOUBLE_EQ(std::get<double>(rotorlab::config::SimulatedPlantSettings(d).scale[0].value), 1.2);
  ASSERT_EQ(d.schedule.size(), 3U);
  EXPECT_DOUBLE_EQ(d.schedule[1].t_s, 10.0);
  EXPECT_DOUBLE_EQ(d.schedule[1].ramp_s, 1.0);
  EXPECT_EQ(d.schedule[2].controller, "pid");
  const auto* lqg = d.FindController("lqg");
  ASSERT_NE(lqg, nullptr);
  bool integral_off = false;
  for (const auto& p : lqg->params) integral_off = integral_off || (p.key == "integral" && std::get<bool>(p.value) == false);
  EXPECT_TRUE(integral_off);
}

TEST(Scenario, UnknownKeysAndBadValuesAreRefusedWithTheirLine) {
  EXPECT_EQ(ErrorOf(std::string(kHead) + "colour = \"red\"\n").key(), "experiment.colour");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[[reference]]\nt = 1\nvalue = [0, 0]\nhold = 2\n").key(), "reference[0].hold");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[[reference]]\nt = 31\nvalue = [0, 0]\n").key(), "reference[0].t");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[[reference]]\nt = 1\nvalue = [0]\n").key(), "reference.value");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[noise]\nsigma = [0.1]\n").key(), "noise.sigma");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[noise]\nsigma = [-0.1, 0.1]\n").key(), "noise.sigma");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[plant.scale]\nk_v = 0\n").key(), "plant.scale.k_v");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[plant.nominal]\nk_v = \"fast\"\n").key(), "plant.nominal.k_v");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[plant.offset]\nk_v = 1\n").key(), "plant.offset");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[[swap]]\nt = 3\ncontroller = \"nope\"\n").key(), "swap.controller");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "[[disturbance]]\nt = 3\nchannel = \"el_torque_nm\"\n").key(), "disturbance[0].value");
  EXPECT_EQ(ErrorOf("[experiment]\nduration_s = 3\n").key(), "experiment.config");
  EXPECT_EQ(ErrorOf("[experiment]\nconfig = \"nowhere.toml\"\nduration_s = 3\n").line(), 0);  // cannot open
  const auto e = ErrorOf(std::string(kHead) + "\n[[swap]]\nt = 3\ncontroller = \"nope\"\n");
  EXPECT_EQ(e.line(), 7);  // the controller key
  EXPECT_NE(std::string(e.what()).find("lqg"), std::string::npos) << e.what();
}

namespace {
// The deployment a scenario derives from a base deployment (both as text) in a scratch directory.
rotorlab::config::Deployment DerivedFrom(const std::string& base, const std::string& scenario) {
  char templ[] = "/tmp/rotorlab-scenario-XXXXXX";
  const std::string tmp = mkdtemp(templ);
  std::ofstream(tmp + "/base.toml") << base;
  const auto s = ParseScenario("[experiment]\nconfig = \"base.toml\"\nduration_s = 1\n" + scenario, tmp + "/s.toml");
  auto d = ParseDeployment(rotorlab::config::ExperimentDeployment(s, kTrmsOutputs, "x"), "derived.toml");
  std::remove((tmp + "/base.toml").c_str());
  rmdir(tmp.c_str());
  return d;
}

// The value of `key` among settings (NaN if absent).
double ValueOf(const std::vector<rotorlab::Setting>& settings, const std::string& key) {
  for (const auto& f : settings) {
    if (f.key == key) return std::get<double>(f.value);
  }
  return std::nan("");
}
}  // namespace

TEST(Scenario, NominalValuesReplaceTheDeploymentsInTheSimulatorOnly) {
  const auto d = DerivedFrom("[rig]\nname = \"b\"\ncontroller = \"pid\"\n[trms.nominal]\nk_v = 0.01\nk_h = 0.005\n[controllers.pid]\nplugin = \"trms_pid\"\n",
                             "[plant.nominal]\nk_v = 0\n");
  const auto simulated = rotorlab::config::SimulatedPlantSettings(d);
  EXPECT_DOUBLE_EQ(ValueOf(simulated.nominal, "k_v"), 0.0);    // replaced, even by what no factor reaches
  EXPECT_DOUBLE_EQ(ValueOf(simulated.nominal, "k_h"), 0.005);  // kept
  EXPECT_DOUBLE_EQ(ValueOf(d.plant.nominal, "k_v"), 0.01) << "the daemon's and the controllers' model is the deployment's";
}

TEST(Scenario, OptionsReplaceTheDeployments) {
  const auto d = DerivedFrom("[rig]\nname = \"b\"\ncontroller = \"pid\"\n[trms]\nmodel = \"TB\"\n[controllers.pid]\nplugin = \"trms_pid\"\n",
                             "[plant.options]\nmodel = \"TA\"\n");
  ASSERT_EQ(d.plant.options.size(), 1U);
  EXPECT_EQ(std::get<std::string>(d.plant.options[0].value), "TA");
}

TEST(Scenario, ScaleFactorsMultiplyTheDeploymentsInTheSimulatorOnly) {
  const auto d = DerivedFrom("[rig]\nname = \"b\"\ncontroller = \"pid\"\n[trms.scale]\nk_v = 2.0\n[controllers.pid]\nplugin = \"trms_pid\"\n",
                             "[plant.scale]\nk_v = 1.5\nk_h = 0.5\n");
  const auto simulated = rotorlab::config::SimulatedPlantSettings(d);
  EXPECT_DOUBLE_EQ(ValueOf(simulated.scale, "k_v"), 3.0);
  EXPECT_DOUBLE_EQ(ValueOf(simulated.scale, "k_h"), 0.5);
  EXPECT_DOUBLE_EQ(ValueOf(d.plant.scale, "k_v"), 2.0) << "the daemon's and the controllers' model is the deployment's";
}
