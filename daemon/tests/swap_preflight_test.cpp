// The swap preflight's arguments: a controller's current parameters written as
// rotorlab-preflight's --params reads them come back as the same settings (an array of one
// stays an array, numbers keep every digit).
#include "rotorlab/daemon/swap_preflight.hpp"

#include <gtest/gtest.h>

#include "rotorlab/preflight/preflight.hpp"

namespace rotorlab::daemon {
namespace {

TEST(SwapPreflight, ParametersRoundTripThroughTheCommandLine) {
  const std::vector<Setting> params{{"kp", 0.1 + 0.2},
                                    {"operating_points", std::vector<double>{0.5}},
                                    {"kd", std::vector<double>{1.5, -2.25e-7}},
                                    {"trim_feedforward", true},
                                    {"anti_windup", std::string("conditional")}};
  const std::string argument = ParamsArgument(params);
  EXPECT_EQ(argument.find(' '), std::string::npos) << argument;
  const std::vector<Setting> back = preflight::ParseParams(argument);
  ASSERT_EQ(back.size(), params.size()) << argument;
  for (size_t i = 0; i < params.size(); ++i) {
    EXPECT_EQ(back[i].key, params[i].key);
    EXPECT_EQ(back[i].value, params[i].value) << params[i].key << " in " << argument;
  }
  EXPECT_EQ(ParamsArgument({}), "");
}

}  // namespace
}  // namespace rotorlab::daemon
