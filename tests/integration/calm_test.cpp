// Every shipped controller's defaults keep the actuator calm at a steady setpoint on its rig's
// sensor model (issue 18 item 10; docs/results.md, "Calm actuators"): over the second half of a
// step run (experiments/calm_*.toml, in lockstep on the whole stack), the median |Δu| per cycle is
// at most 0.5 % of the input's range and no cycle is saturated, for every input.
// All seven shipped controllers, with their shipped deployments' parameters.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "child_process.hpp"

namespace {

const std::string kBin = ROTORLAB_BIN_DIR;
constexpr double kMaxMedianStepPct = 0.5;  // the bound: % of the input range per cycle

// Every value of `"key":NUMBER` in a JSON text, in order (metrics.json has one per input).
std::vector<double> Values(const std::string& json, const std::string& key) {
  std::vector<double> out;
  const std::string needle = "\"" + key + "\":";
  for (size_t at = json.find(needle); at != std::string::npos; at = json.find(needle, at + 1)) out.push_back(std::strtod(json.c_str() + at + needle.size(), nullptr));
  return out;
}

class CalmActuator : public ::testing::TestWithParam<std::string> {};

TEST_P(CalmActuator, AtASteadySetpoint) {
  const std::string name = GetParam();
  const std::string dir = rotorlab::testing::MakeScratchDir("calm-" + name);
  const std::string scenario = std::string(ROTORLAB_SOURCE_DIR) + "/experiments/calm_" + name + ".toml";
  rotorlab::testing::ChildProcess run({kBin + "/rotorlab", "experiment", scenario, "--out", dir + "/run", "--no-plots", "-q"}, dir + "/out.txt", dir + "/err.txt");
  ASSERT_EQ(run.WaitFor(200.0), 0) << run.Stderr();
  const std::string metrics = rotorlab::testing::ChildProcess::ReadFile(dir + "/run/metrics.json");
  const std::string inputs = metrics.substr(metrics.find("\"inputs\":"));
  const auto median_pct = Values(inputs, "steady_median_abs_du_pct");
  const auto saturated = Values(inputs, "steady_saturated_fraction");
  ASSERT_FALSE(median_pct.empty()) << metrics;
  ASSERT_EQ(median_pct.size(), saturated.size());
  std::string figure;
  for (size_t j = 0; j < median_pct.size(); ++j) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%su%zu median |du| %.4f %% of range, saturated %.1f %%", j == 0 ? "" : "; ", j, median_pct[j], 100.0 * saturated[j]);
    figure += buf;
    EXPECT_LE(median_pct[j], kMaxMedianStepPct) << name << " input " << j << ": " << inputs;
    EXPECT_EQ(saturated[j], 0.0) << name << " input " << j << ": " << inputs;
  }
  std::printf("[ figure ] calm_%s, second half: %s\n", name.c_str(), figure.c_str());
}

INSTANTIATE_TEST_SUITE_P(ShippedControllers, CalmActuator,
                         ::testing::Values("trms_pid", "pid_c", "lqg", "lmn_hinf", "flc_t1", "flc_it2", "quad_pid"),
                         [](const ::testing::TestParamInfo<std::string>& param) { return param.param; });

}  // namespace
