// The envelope by default (plants/deployment_plant.hpp): a deployment without rig.output_min/max
// gets its plant's mechanical stops less a margin; references outside the envelope are refused
// with the range, wherever they are written.
#include "rotorlab/plants/deployment_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "rotorlab/config/error.hpp"
#include "rotorlab/plants/ce150.hpp"
#include "rotorlab/plants/trms.hpp"

namespace rotorlab::plants {
namespace {

config::Deployment Parse(const std::string& rig_extra, const std::string& extra = "") {
  return config::ParseDeployment("[rig]\nname = \"t\"\ncontroller = \"c\"\n" + rig_extra + "[controllers.c]\nplugin = \"x\"\n" + extra, "t.toml");
}

config::Deployment Resolved(config::Deployment d) {
  const auto plant = MakeDeploymentPlant(d);
  ResolveEnvelope(d, *plant);
  return d;
}

std::string RefusalOf(const config::Deployment& d) {
  try {
    (void)Resolved(d);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(DefaultEnvelope, IsTheStopsLessFivePercentOfTheirSpan) {
  const config::Deployment d = Resolved(Parse(""));
  ASSERT_EQ(d.rig.output_min.size(), 2U);
  const trms::TbParams p;
  const double az_margin = kEnvelopeMarginOfSpan * (p.az_stop_max_rad - p.az_stop_min_rad);
  const double el_margin = kEnvelopeMarginOfSpan * (p.el_stop_max_rad - p.el_stop_min_rad);
  EXPECT_DOUBLE_EQ(d.rig.output_min[trms::kAzOut], p.az_stop_min_rad + az_margin);
  EXPECT_DOUBLE_EQ(d.rig.output_max[trms::kAzOut], p.az_stop_max_rad - az_margin);
  EXPECT_DOUBLE_EQ(d.rig.output_min[trms::kElOut], p.el_stop_min_rad + el_margin);
  EXPECT_DOUBLE_EQ(d.rig.output_max[trms::kElOut], p.el_stop_max_rad - el_margin);
  EXPECT_TRUE(d.rig.envelope_from_stops);
  const std::vector<std::string> labels{"az[rad]", "el[rad]"};
  EXPECT_EQ(config::EnvelopeText(d.rig, labels),
            "az[rad] [-2.25, 2.25], el[rad] [-1.44226, 0.87146] (mechanical stops less a margin); rate az[rad] <= 15/s, el[rad] <= 6/s over 20 ms "
            "(the plant's speed bounds)");
}

TEST(DefaultEnvelope, TheRateEnvelopeIsThePlantsSpeedBoundsUnlessTheDeploymentSetsOne) {
  const config::Deployment d = Resolved(Parse(""));
  const trms::TbParams p;
  ASSERT_EQ(d.rig.output_rate_max.size(), 2U);
  EXPECT_EQ(d.rig.output_rate_max[trms::kAzOut], p.az_speed_max_radps);
  EXPECT_EQ(d.rig.output_rate_max[trms::kElOut], p.el_speed_max_radps);
  EXPECT_TRUE(d.rig.rate_from_model);
  const config::Deployment own = Resolved(Parse("output_rate_max = [20.0, 8.0]\nrate_window_ms = 50\n"));
  EXPECT_EQ(own.rig.output_rate_max, (std::vector<double>{20.0, 8.0}));
  EXPECT_FALSE(own.rig.rate_from_model);
  EXPECT_NE(config::EnvelopeText(own.rig, std::vector<std::string>{"az[rad]", "el[rad]"}).find("; rate az[rad] <= 20/s, el[rad] <= 8/s over 50 ms (the deployment's)"),
            std::string::npos);
  const config::Deployment tuned = Resolved(Parse("", "[trms]\nelevation_speed_max = 4.5\n"));
  EXPECT_EQ(tuned.rig.output_rate_max[trms::kElOut], 4.5);
  const config::Deployment reciprocal = Resolved(Parse("plant = \"ce150\"\n", "[ce150]\ninertia_mode = \"reciprocal\"\n"));
  EXPECT_EQ(reciprocal.rig.output_rate_max[0], ce150::kReciprocalElSpeedMaxRadps) << "a model 600 times faster has its own bound";
  const config::Deployment quad = Resolved(Parse("plant = \"quadrotor\"\n"));
  EXPECT_TRUE(quad.rig.output_rate_max.empty());
}

TEST(DefaultEnvelope, FollowsTheOutputsZeroAndTheStopsSettings) {
  // elevation_zero = "rest": the encoder reads 0 at rest, so the envelope moves with the output.
  const config::Deployment rest = Resolved(Parse("", "[trms]\nelevation_zero = \"rest\"\nelevation_stops = [-0.8, 0.8]\n"));
  const double offset = -trms::RestElevation({});
  EXPECT_NEAR(rest.rig.output_min[trms::kElOut], -0.8 + 0.08 + offset, 1e-12);
  EXPECT_NEAR(rest.rig.output_max[trms::kElOut], 0.8 - 0.08 + offset, 1e-12);
}

TEST(DefaultEnvelope, LeavesADeploymentsOwnEnvelopeAndAPlantWithoutStopsAlone) {
  const config::Deployment own = Resolved(Parse("output_min = [-3.0, -1.2]\noutput_max = [3.0, 1.2]\n"));
  EXPECT_EQ(own.rig.output_min, (std::vector<double>{-3.0, -1.2}));
  EXPECT_FALSE(own.rig.envelope_from_stops);
  const config::Deployment quad = Resolved(Parse("plant = \"quadrotor\"\n"));
  EXPECT_TRUE(quad.rig.output_min.empty());
  EXPECT_EQ(config::EnvelopeText(quad.rig, std::vector<std::string>{"x[m]"}), "none");
}

TEST(DefaultEnvelope, RefusesReferencesOutsideItWithTheRange) {
  EXPECT_NE(RefusalOf(Parse("reference = [0.2, 1.5]\n")).find("t.toml:4: key 'rig.reference': reference 1 = 1.5 is outside the rig's envelope [-1.44226, 0.87146]"),
            std::string::npos)
      << RefusalOf(Parse("reference = [0.2, 1.5]\n"));
  const std::string scheduled = RefusalOf(Parse("", "[[schedule]]\nt_s = 5.0\nreference = [3.0, 0.1]\n"));
  EXPECT_NE(scheduled.find("key 'schedule.reference': reference 0 = 3 is outside the rig's envelope [-2.25, 2.25]"), std::string::npos) << scheduled;
  EXPECT_EQ(RefusalOf(Parse("reference = [0.2, 0.5]\n")), "");
}

// Every shipped deployment: an envelope on every output of a rig with stops, and its references inside.
TEST(DefaultEnvelope, EveryShippedDeploymentHasOne) {
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(ROTORLAB_SOURCE_DIR "/config")) {
    if (entry.path().extension() != ".toml") continue;
    const config::Deployment d = Resolved(config::LoadDeployment(entry.path().string()));
    const auto plant = MakeDeploymentPlant(d);
    if (plant->stops().empty()) continue;
    ++checked;
    for (size_t i = 0; i < plant->num_outputs(); ++i) {
      EXPECT_TRUE(std::isfinite(d.rig.output_min.at(i)) && std::isfinite(d.rig.output_max.at(i))) << entry.path() << " output " << i;
    }
  }
  EXPECT_GE(checked, 8);
}

}  // namespace
}  // namespace rotorlab::plants
