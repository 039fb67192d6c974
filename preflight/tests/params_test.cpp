// --params of `rotorlab controller check`: numbers, booleans, arrays in brackets, text; a bad entry
// is refused with its name.
#include <gtest/gtest.h>

#include "rotorlab/preflight/preflight.hpp"

namespace rotorlab::preflight {
namespace {

TEST(Params, EveryKindAndArraysWithCommas) {
  const auto p = ParseParams("kp=1.5,kd=[0.5, 1.5,2],trim=true,output=incremental");
  ASSERT_EQ(p.size(), 4U);
  EXPECT_EQ(std::get<double>(p[0].value), 1.5);
  EXPECT_EQ(std::get<std::vector<double>>(p[1].value), (std::vector<double>{0.5, 1.5, 2.0}));
  EXPECT_EQ(std::get<bool>(p[2].value), true);
  EXPECT_EQ(std::get<std::string>(p[3].value), "incremental");
  EXPECT_TRUE(ParseParams("").empty());
}

// The daemon's swap preflight writes a controller's parameters so (daemon::ParamsArgument): an
// array of one stays an array.
TEST(Params, AnArrayOfOneInBracketsIsAnArray) {
  const auto p = ParseParams("operating_points=[0.5],kp=0.5");
  ASSERT_EQ(p.size(), 2U);
  EXPECT_EQ(std::get<std::vector<double>>(p[0].value), (std::vector<double>{0.5}));
  EXPECT_EQ(std::get<double>(p[1].value), 0.5);
}

TEST(Params, ABadEntryIsNamed) {
  EXPECT_THROW((void)ParseParams("kp"), std::invalid_argument);
  try {
    (void)ParseParams("kd=[1,x]");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'kd'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rotorlab::preflight
