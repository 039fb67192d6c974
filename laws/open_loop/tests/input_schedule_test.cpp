#include "input_schedule.hpp"

#include <gtest/gtest.h>

using rotorlab::laws::InputSchedule;
using rotorlab::laws::InputScheduleConfig;

TEST(InputSchedule, HoldsEachStepUntilTheNext) {
  InputSchedule s({.times_s = {0.0, 1.0, 2.5}, .inputs = {0, 0, 1, 0, 1, -0.5}, .n_inputs = 2});
  EXPECT_EQ(s.At(0.0)[0], 0.0);
  EXPECT_EQ(s.At(0.999)[0], 0.0);
  EXPECT_EQ(s.At(1.0)[0], 1.0);
  EXPECT_EQ(s.At(2.4)[1], 0.0);
  EXPECT_EQ(s.At(2.5)[1], -0.5);
  EXPECT_EQ(s.At(100.0)[1], -0.5);
  EXPECT_EQ(s.At(1.5)[0], 1.0);  // time back (a restart): found again
  EXPECT_EQ(s.At(0.5)[0], 0.0);
}

TEST(InputSchedule, BeforeTheFirstStepItsInputs) {
  InputSchedule s({.times_s = {2.0}, .inputs = {0.7}, .n_inputs = 1});
  EXPECT_EQ(s.At(0.0)[0], 0.7);
}

TEST(InputSchedule, RefusesWhatIsNotASchedule) {
  EXPECT_THROW(InputSchedule({.times_s = {}, .inputs = {}, .n_inputs = 2}), std::invalid_argument);
  EXPECT_THROW(InputSchedule({.times_s = {0, 0}, .inputs = {0, 0, 0, 0}, .n_inputs = 2}), std::invalid_argument);
  EXPECT_THROW(InputSchedule({.times_s = {-1}, .inputs = {0, 0}, .n_inputs = 2}), std::invalid_argument);
  try {
    InputSchedule({.times_s = {0, 1}, .inputs = {0, 0, 1}, .n_inputs = 2});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "open loop: 'inputs' needs 2 values per step (4 for 2 steps), it has 3");
  }
}
