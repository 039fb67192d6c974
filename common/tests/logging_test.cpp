// The repeat limiter: a burst per window per kind, the suppressed count reported with the next
// message that passes; kinds independent. And Configure refuses an unknown level or target.
#include "rotorlab/common/logging.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

using rotorlab::logging::RepeatLimiter;

TEST(Logging, RepeatLimiterLetsABurstThroughAndCountsTheRest) {
  RepeatLimiter limiter(3, std::chrono::milliseconds(200));
  uint64_t suppressed = 99;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(limiter.Allow("stale", &suppressed));
    EXPECT_EQ(suppressed, 0U);
  }
  for (int i = 0; i < 7; ++i) EXPECT_FALSE(limiter.Allow("stale", &suppressed));
  EXPECT_TRUE(limiter.Allow("other", &suppressed));  // another kind has its own budget
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  ASSERT_TRUE(limiter.Allow("stale", &suppressed));
  EXPECT_EQ(suppressed, 7U);
  ASSERT_TRUE(limiter.Allow("stale", &suppressed));
  EXPECT_EQ(suppressed, 0U);
}

TEST(Logging, ConfigureRefusesUnknownLevelsAndTargets) {
  EXPECT_THROW(rotorlab::logging::Configure("t", {"loud", "stderr"}), std::invalid_argument);
  EXPECT_THROW(rotorlab::logging::Configure("t", {"info", "syslog"}), std::invalid_argument);
  EXPECT_NO_THROW(rotorlab::logging::Configure("t", {"debug", "stderr"}));
}
