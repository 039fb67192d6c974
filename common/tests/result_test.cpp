#include "rotorlab/common/result.hpp"

#include <gtest/gtest.h>

namespace {
enum class TestError { kBad, kWorse };

rotorlab::Result<int, TestError> Half(int x) {
  if (x % 2 != 0) return rotorlab::MakeErr(TestError::kBad);
  return x / 2;
}
}  // namespace

TEST(Result, CarriesValueOrError) {
  auto good = Half(8);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(good.value(), 4);
  auto bad = Half(3);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error(), TestError::kBad);
  EXPECT_EQ(bad.value_or(-1), -1);
}

TEST(Status, DefaultIsOk) {
  rotorlab::Status<TestError> s;
  EXPECT_TRUE(s.ok());
  rotorlab::Status<TestError> f = rotorlab::MakeErr(TestError::kWorse);
  EXPECT_FALSE(f.ok());
  EXPECT_EQ(f.error(), TestError::kWorse);
}
