// The fit figures (ident/residual_tests.hpp): NRMSE as `compare` defines it; white noise passes the
// whiteness, Ljung–Box and independence tests as often as their 99 % level says, a coloured or
// input-correlated residual fails them.
#include "rotorlab/ident/residual_tests.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace rotorlab::ident;

TEST(ResidualTests, FitPercentIsCompareNrmse) {
  const std::vector<double> y{1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(FitPercent(y, y), 100.0);
  EXPECT_NEAR(FitPercent(y, {2.5, 2.5, 2.5, 2.5}), 0.0, 1e-12) << "the mean fits 0 %";
  // ‖y − ŷ‖ = 1, ‖y − ȳ‖ = √5: 100 (1 − 1/√5).
  EXPECT_NEAR(FitPercent(y, {1, 2, 3, 5}), 100.0 * (1.0 - 1.0 / std::sqrt(5.0)), 1e-12);
  EXPECT_THROW(FitPercent(y, {1, 2}), std::invalid_argument);
}

TEST(ResidualTests, WhiteNoisePassesAndColouredNoiseFails) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n01;
  int white_passed = 0, lb_passed = 0;
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<double> e(4000);
    for (double& v : e) v = n01(rng);
    white_passed += Whiteness(e, 25).passed ? 1 : 0;
    lb_passed += LjungBoxTest(e, 25).passed ? 1 : 0;
  }
  // At most two lags of 25 outside a 99 % bound: P ≈ 0.998; Ljung–Box at 99 %.
  EXPECT_GE(white_passed, 97);
  EXPECT_GE(lb_passed, 95);
  std::vector<double> coloured(4000);
  double state = 0;
  for (double& v : coloured) v = state = 0.8 * state + n01(rng);
  const auto w = Whiteness(coloured, 25);
  EXPECT_FALSE(w.passed);
  EXPECT_NEAR(w.r[0], 0.8, 0.05) << "AR(1) with a = 0.8: r(1) = 0.8";
  EXPECT_FALSE(LjungBoxTest(coloured, 25).passed);
}

TEST(ResidualTests, AResidualThatFollowsTheInputFailsIndependence) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  std::vector<double> u(4000), e(4000), leaky(4000);
  for (size_t k = 0; k < u.size(); ++k) {
    u[k] = n01(rng);
    e[k] = n01(rng);
    leaky[k] = e[k] + (k >= 3 ? 0.3 * u[k - 3] : 0.0);  // an unexplained input path, 3 samples late
  }
  EXPECT_TRUE(CrossCorrelation(e, u, 25).passed);
  const auto c = CrossCorrelation(leaky, u, 25);
  EXPECT_FALSE(c.passed);
  EXPECT_GT(c.r[25 + 3], 0.25) << "the peak at lag +3";
}
