// The campaign spec (config/campaign.hpp): draws reproducible from (seed, index), inside their
// ranges with the right moments, a grid swept in order, the run scenario carrying the draw, and
// bad specs refused by line and key.
#include "rotorlab/config/campaign.hpp"

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "rotorlab/config/error.hpp"

namespace {

namespace fs = std::filesystem;
using rotorlab::config::CampaignSpec;
using rotorlab::config::ConfigError;

std::string WriteFiles(const std::string& tag, const std::string& spec) {
  const fs::path dir = fs::temp_directory_path() / ("rotorlab-campaign-test-" + tag + "-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "scenario.toml") << "[experiment]\nconfig = \"" << ROTORLAB_SOURCE_DIR << "/config/trms-lqg.toml\"\ncontroller = \"lqg\"\n"
                                       << "duration_s = 5.0\nseed = 3\n[noise]\nsigma = [0.002, 0.004]\n[plant.scale]\nk_v = 1.1\n";
  std::ofstream(dir / "spec.toml") << spec;
  return (dir / "spec.toml").string();
}

const char* kSpec = R"(scenario = "scenario.toml"
runs = 3000
seed = 7
[vary."plant.k_v"]
uniform = [0.8, 1.2]
[vary."noise.sigma"]
normal = [1.0, 0.1]
[grid."plant.T_mr"]
values = [0.9, 1.1]
)";

TEST(Campaign, DrawsAreReproducibleInRangeAndOfTheRightMoments) {
  const CampaignSpec spec = rotorlab::config::LoadCampaign(WriteFiles("draws", kSpec));
  ASSERT_EQ(spec.vary.size(), 2U);
  ASSERT_EQ(spec.grid.size(), 1U);
  EXPECT_EQ(rotorlab::config::CampaignRunCount(spec), 6000U);
  // In name order: noise.sigma, then plant.k_v.
  ASSERT_EQ(spec.vary[0].name, "noise.sigma");
  ASSERT_EQ(spec.vary[1].name, "plant.k_v");
  EXPECT_DOUBLE_EQ(spec.vary[1].base, 1.1);  // the scenario's own factor is what a draw multiplies
  double sum_u = 0, sum_n = 0, sum_n2 = 0;
  const uint64_t n = spec.runs;
  for (uint64_t i = 0; i < n; ++i) {
    const auto d = rotorlab::config::DrawRun(spec, i);
    const auto again = rotorlab::config::DrawRun(spec, i);
    ASSERT_EQ(d.factors, again.factors);
    ASSERT_EQ(d.seed, again.seed);
    ASSERT_GE(d.factors[1], 0.8);
    ASSERT_LT(d.factors[1], 1.2);
    EXPECT_EQ(d.factors[2], 0.9);  // the first grid point's runs
    sum_u += d.factors[1];
    sum_n += d.factors[0];
    sum_n2 += d.factors[0] * d.factors[0];
  }
  EXPECT_EQ(rotorlab::config::DrawRun(spec, n).factors[2], 1.1);  // the second grid point
  EXPECT_NE(rotorlab::config::DrawRun(spec, 0).seed, rotorlab::config::DrawRun(spec, 1).seed);
  // 3000 draws: the standard error of U(0.8, 1.2)'s mean is 0.0021, of N(1, 0.1)'s 0.0018.
  const auto count = static_cast<double>(n);
  EXPECT_NEAR(sum_u / count, 1.0, 0.01);
  const double mean = sum_n / count;
  EXPECT_NEAR(mean, 1.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum_n2 / count - mean * mean), 0.1, 0.01);
}

TEST(Campaign, ARunsScenarioCarriesItsDraw) {
  const CampaignSpec spec = rotorlab::config::LoadCampaign(WriteFiles("text", kSpec));
  const auto draw = rotorlab::config::DrawRun(spec, 42);
  const toml::table s = toml::parse(rotorlab::config::RunScenarioText(spec, draw));
  EXPECT_DOUBLE_EQ(s["plant"]["scale"]["k_v"].value<double>().value(), 1.1 * draw.factors[1]);
  EXPECT_DOUBLE_EQ(s["plant"]["scale"]["T_mr"].value<double>().value(), draw.factors[2]);
  EXPECT_DOUBLE_EQ(s["noise"]["sigma"][1].value<double>().value(), 0.004 * draw.factors[0]);
  EXPECT_EQ(s["experiment"]["seed"].value<int64_t>().value(), static_cast<int64_t>(draw.seed));
  EXPECT_TRUE(fs::path(s["experiment"]["config"].value<std::string>().value()).is_absolute());
}

TEST(Campaign, BadSpecsAreRefusedByLineAndKey) {
  auto refused = [](const std::string& tag, const std::string& spec, const std::string& expected) {
    try {
      (void)rotorlab::config::LoadCampaign(WriteFiles(tag, spec));
      ADD_FAILURE() << "accepted: " << spec;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  refused("name", "scenario = \"scenario.toml\"\nruns = 2\nseed = 1\n[vary.k_v]\nuniform = [0.8, 1.2]\n", "expected plant.NAME, noise.sigma or controller.NAME");
  refused("range", "scenario = \"scenario.toml\"\nruns = 2\nseed = 1\n[vary.\"plant.k_v\"]\nuniform = [1.2, 0.8]\n", "expected lo < hi");
  refused("param", "scenario = \"scenario.toml\"\nruns = 2\nseed = 1\n[vary.\"controller.nonesuch\"]\nuniform = [0.8, 1.2]\n", "no number parameter 'nonesuch'");
  refused("runs", "scenario = \"scenario.toml\"\nruns = 0\nseed = 1\n", "key 'runs'");
  refused("key", "scenario = \"scenario.toml\"\nruns = 2\nseed = 1\nworkers = 3\n", "key 'workers': unknown key");
}

}  // namespace
