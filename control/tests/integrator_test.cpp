#include "rotorlab/control/integrators.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rotorlab/control/numerical_jacobian.hpp"

namespace {
// Harmonic oscillator with a forcing input: ẋ0 = x1, ẋ1 = −x0 + u.
void Oscillator(std::span<const double> x, std::span<const double> u, std::span<double> xdot) noexcept {
  xdot[0] = x[1];
  xdot[1] = -x[0] + u[0];
}
}  // namespace

TEST(Rk4, MatchesAnalyticSolution) {
  std::array<double, 2> x{1.0, 0.0};
  const std::array<double, 1> u{0.0};
  const double h = 1e-3;
  for (int k = 0; k < 1000; ++k) rotorlab::control::Rk4Step(Oscillator, std::span<double>(x), u, h);
  EXPECT_NEAR(x[0], std::cos(1.0), 1e-12);
  EXPECT_NEAR(x[1], -std::sin(1.0), 1e-12);
}

TEST(Rk4, FourthOrderConvergence) {
  auto error_at = [](double h) {
    std::array<double, 2> x{1.0, 0.0};
    const std::array<double, 1> u{0.0};
    const int steps = static_cast<int>(std::lround(2.0 / h));
    for (int k = 0; k < steps; ++k) rotorlab::control::Rk4Step(Oscillator, std::span<double>(x), u, h);
    return std::abs(x[0] - std::cos(2.0));
  };
  const double ratio = error_at(0.1) / error_at(0.05);
  EXPECT_NEAR(ratio, 16.0, 1.5);  // halving h divides the error by 2^4
}

TEST(NumericalJacobian, LinearSystemIsExact) {
  Eigen::VectorXd x(2), u(1);
  x << 0.3, -0.2;
  u << 0.1;
  const auto lin = rotorlab::control::NumericalJacobian(Oscillator, x, u);
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, -1, 0;
  EXPECT_LT((lin.A - a).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(lin.B(1, 0), 1.0, 1e-8);
  EXPECT_NEAR(lin.B(0, 0), 0.0, 1e-8);
}
