// The linear certificate on systems whose answers are known by hand: the ERA realization
// reproduces a controller's impulse response, and the closed loop's spectral radius and margins
// of x⁺ = 0.9 x + u, y = x under u = −k y are those of L(z) = k / (z − 0.9).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "certificate.hpp"

namespace rotorlab::preflight {
namespace {

control::StateSpace FirstOrderPlant(double pole, double period_s) {
  control::StateSpace p;
  p.A = Eigen::MatrixXd::Constant(1, 1, pole);
  p.B = Eigen::MatrixXd::Constant(1, 1, 1.0);
  p.C = Eigen::MatrixXd::Constant(1, 1, 1.0);
  p.D = Eigen::MatrixXd::Zero(1, 1);
  p.sample_time_s = period_s;
  return p;
}

std::vector<Eigen::MatrixXd> StaticGain(double gain, size_t length) {
  std::vector<Eigen::MatrixXd> h(length, Eigen::MatrixXd::Zero(1, 1));
  h[0](0, 0) = gain;
  return h;
}

TEST(Certificate, AStaticGainClosesThePoleWhereTheAlgebraSaysWithItsMargins) {
  const double k = 0.5;
  const Certificate c = Certify(FirstOrderPlant(0.9, 0.01), StaticGain(-k, 122), {"u"});
  EXPECT_EQ(c.controller_order, 0U);
  EXPECT_NEAR(c.spectral_radius, 0.4, 1e-12);
  ASSERT_EQ(c.margins.size(), 1U);
  // Phase crossover at z = −1: |L| = k / 1.9, so GM = 20 log10(1.9 / k).
  EXPECT_FALSE(c.margins[0].gain_margin_infinite);
  EXPECT_NEAR(c.margins[0].gain_margin_db, 20.0 * std::log10(1.9 / k), 0.05);
  // Gain crossover: |e^{jθ} − 0.9| = k → cos θ = (1.81 − k²) / 1.8; PM = 180° − arg(e^{jθ} − 0.9).
  const double theta = std::acos((1.81 - k * k) / 1.8);
  const double pm = 180.0 - std::atan2(std::sin(theta), std::cos(theta) - 0.9) * 180.0 / std::numbers::pi;
  EXPECT_NEAR(c.margins[0].phase_margin_deg, pm, 0.2);
}

TEST(Certificate, PositiveFeedbackIsUnstable) {
  const Certificate c = Certify(FirstOrderPlant(0.9, 0.01), StaticGain(+0.5, 122), {"u"});
  EXPECT_NEAR(c.spectral_radius, 1.4, 1e-12);
}

TEST(Certificate, TheRealizationReproducesADynamicControllersImpulseResponse) {
  // A discrete PI: ξ⁺ = ξ + T e, u = kp e + ki ξ with e = −y, and a first-order lag on top.
  const double T = 0.001, kp = 2.0, ki = 5.0;
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D(1, 1);
  A << 1.0, 0.0, 0.0, 0.95;
  B << -T, -0.05;
  C << ki, 3.0;
  D << -kp;
  std::vector<Eigen::MatrixXd> h(122);
  h[0] = D;
  Eigen::MatrixXd Ak = Eigen::MatrixXd::Identity(2, 2);
  for (size_t k = 1; k < h.size(); ++k) {
    h[k] = C * Ak * B;
    Ak = A * Ak;
  }
  const control::StateSpace r = Realize(h, T);
  EXPECT_EQ(r.states(), 2);
  Eigen::MatrixXd Rk = Eigen::MatrixXd::Identity(r.states(), r.states());
  for (size_t k = 1; k < h.size(); ++k) {
    EXPECT_NEAR((r.C * Rk * r.B)(0, 0), h[k](0, 0), 1e-9 * std::max(1.0, std::abs(h[k](0, 0)))) << "k = " << k;
    Rk = r.A * Rk;
  }
  const Eigen::VectorXcd poles = r.A.eigenvalues();
  std::vector<double> magnitudes{std::abs(poles(0)), std::abs(poles(1))};
  std::sort(magnitudes.begin(), magnitudes.end());
  EXPECT_NEAR(magnitudes[0], 0.95, 1e-8);
  EXPECT_NEAR(magnitudes[1], 1.0, 1e-8) << "the integrator";
}

// A controller with a slow mode (τ = 20 s at 1 kHz), a fast one and an integrator, its impulse
// response over 6 s with rounding-sized noise on it, as the preflight measures it: the lags spread
// over the window (HankelLags) resolve the slow pole, and the noise adds no state of its own.
TEST(Certificate, SlowModesAreResolvedAndNoiseAddsNoState) {
  constexpr double T = 1e-3;
  const double slow = std::exp(-T / 20.0), fast = 0.9;
  const std::vector<double> poles{1.0, slow, fast}, residues{2e-4, 5e-3, -0.3};
  std::vector<Eigen::MatrixXd> h(6004, Eigen::MatrixXd::Zero(1, 1));
  h[0](0, 0) = -1.5;
  uint64_t state = 12345;  // a fixed LCG: the same "rounding" every run
  for (size_t k = 1; k < h.size(); ++k) {
    for (size_t i = 0; i < poles.size(); ++i) h[k](0, 0) += residues[i] * std::pow(poles[i], static_cast<double>(k - 1));
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    h[k](0, 0) += 1e-11 * (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5);
  }
  const std::vector<size_t> lags = HankelLags(h.size());
  EXPECT_EQ(lags.front(), 0U);
  EXPECT_LE(lags.size(), 60U);
  EXPECT_GE(2 * lags.back() + 2, 5000U) << "the lags reach across the window";
  const control::StateSpace r = Realize(h, T);
  ASSERT_EQ(r.states(), 3) << "the three modes, none from the noise";
  const Eigen::VectorXcd found = r.A.eigenvalues();
  std::vector<double> magnitudes;
  for (Eigen::Index i = 0; i < found.size(); ++i) magnitudes.push_back(std::abs(found(i)));
  std::sort(magnitudes.begin(), magnitudes.end());
  EXPECT_NEAR(magnitudes[0], fast, 1e-6);
  EXPECT_NEAR(magnitudes[1], slow, 1e-7) << "the 20 s mode, |ln z| / T to 10 %: " << std::log(magnitudes[1]) / T;
  EXPECT_NEAR(magnitudes[2], 1.0, 1e-7) << "the integrator";
}

}  // namespace
}  // namespace rotorlab::preflight
