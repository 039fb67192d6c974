// The speed bounds behind the default rate envelope (MechanicalStop::max_speed): a healthy rig must
// never trip its rate fault, so no motion the model can make, under any input within its limits,
// may come near the bound. Searched two ways: every two-phase bang-bang corner sequence and
// velocity-pumping (FastestStopToStopMotion), and long random bang-bang sequences.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "rotorlab/plants/fastest_motion.hpp"
#include "rotorlab/plants/plant_factory.hpp"

namespace rotorlab::plants {
namespace {

// The margin kept below each bound: what the search finds must stay under bound / 1.25.
constexpr double kMargin = 1.25;

struct Variant {
  const char* plant;
  const char* option;  // "" or key=value
  const char* value;
};

std::unique_ptr<Plant> Make(const Variant& v) {
  PlantSettings s;
  s.table = v.plant;
  if (std::string(v.option).size() > 0) s.options.push_back({v.option, std::string(v.value), 0});
  return MakePlant(v.plant, s);
}

class SpeedBound : public ::testing::TestWithParam<Variant> {};

TEST_P(SpeedBound, NoBangBangMotionComesNearIt) {
  const auto plant = Make(GetParam());
  ASSERT_FALSE(plant->stops().empty());
  std::vector<double> fastest(plant->num_outputs(), 0.0);
  for (const OutputSpeed& o : FastestStopToStopMotion(*plant)) fastest[o.output] = o.max_per_s;
  for (uint64_t seed = 101; seed <= 104; ++seed) {
    const auto random = FastestRandomMotion(*plant, seed, 200);
    for (size_t i = 0; i < fastest.size(); ++i) fastest[i] = std::max(fastest[i], random[i]);
  }
  for (const MechanicalStop& stop : plant->stops()) {
    const std::string name(plant->output_names()[stop.output]);
    EXPECT_GT(fastest[stop.output], 0.0) << name << ": the search moved nothing";
    EXPECT_LT(fastest[stop.output] * kMargin, stop.max_speed) << name << " reaches " << fastest[stop.output] << " per s";
    EXPECT_GT(fastest[stop.output] * 20.0, stop.max_speed) << name << ": a bound this loose would miss a runaway";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryStoppedModel, SpeedBound,
                         ::testing::Values(Variant{"trms", "", ""}, Variant{"trms", "model", "TA"}, Variant{"trms", "params", "S1"},
                                           Variant{"ce150", "", ""}, Variant{"ce150", "inertia_mode", "reciprocal"}));

}  // namespace
}  // namespace rotorlab::plants
