// The H∞ wrappers against SLICOT's own example programs (SB10FD.dat/.res and AB13DD.dat/.res in
// libslicot-doc: they pin the argument passing), the AB13DD norm of closed forms, and the
// mixed-sensitivity plant on a small plant: structure, a stable design with ‖T_zw‖∞ below γ, and
// the T(0) = I bound on γ_opt for an integrating plant.
#include "rotorlab/control/hinf.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace rotorlab::control;
using Eigen::MatrixXd;

namespace {
MatrixXd Rows(Eigen::Index r, Eigen::Index c, std::initializer_list<double> v) {
  MatrixXd m(r, c);
  auto it = v.begin();
  for (Eigen::Index i = 0; i < r; ++i) {
    for (Eigen::Index j = 0; j < c; ++j) m(i, j) = *it++;
  }
  return m;
}
}  // namespace

TEST(Hinf, Sb10fdExampleGivesItsPublishedClosedLoop) {
  GeneralizedPlant p;
  p.p.A = Rows(6, 6, {-1, 0, 4, 5, -3, -2, -2, 4, -7, -2, 0, 3, -6, 9, -5, 0, 2, -1, -8, 4, 7, -1, -3, 0, 2, 5, 8, -9, 1, -4, 3, -5, 8, 0, 2, -6});
  p.p.B = Rows(6, 5, {-3, -4, -2, 1, 0, 2, 0, 1, -5, 2, -5, -7, 0, 7, -2, 4, -6, 1, 1, -2, -3, 9, -8, 0, 5, 1, -2, 3, -6, -2});
  p.p.C = Rows(5, 6, {1, -1, 2, -4, 0, -3, -3, 0, 5, -1, 1, 1, -7, 5, 0, -8, 2, -2, 9, -3, 4, 0, 3, 7, 0, 1, -2, 1, -6, -2});
  p.p.D = Rows(5, 5, {1, -2, -3, 0, 0, 0, 4, 0, 1, 0, 5, -3, -4, 0, 1, 0, 1, 0, 1, -3, 0, 0, 1, 7, 1});
  p.nw = 3;
  p.nu = 2;
  p.nz = 3;
  p.ny = 2;
  const auto k = HinfController(p, 15.0);
  ASSERT_TRUE(k.ok()) << HinfErrorText(k.error());
  EXPECT_NEAR(k.value().D(0, 0), 0.0554, 5e-4);
  EXPECT_NEAR(k.value().D(1, 0), -0.3195, 5e-4);
  EXPECT_NEAR(k.value().D(0, 1), 0.1334, 5e-4);
  EXPECT_NEAR(k.value().A(0, 1), 14.7367, 5e-3);
  Eigen::VectorXd re = Eigen::EigenSolver<MatrixXd>(LowerLft(p, k.value()).A, false).eigenvalues().real();
  std::vector<double> got(re.data(), re.data() + re.size());
  std::vector<double> published{-107.31, -66.556, -38.269, -38.269, -20.089, -6.2557, -6.2557, -3.2405, -3.2405, -1.7178, -4.1466, -7.6437};
  std::sort(got.begin(), got.end());
  std::sort(published.begin(), published.end());
  ASSERT_EQ(got.size(), published.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], published[i], 1e-3 * std::abs(published[i]) + 1e-3) << i;
  // Below the admissible range the routine refuses.
  EXPECT_FALSE(HinfController(p, 0.1).ok());
}

TEST(Hinf, Ab13ddExampleAndClosedForms) {
  StateSpace t;
  t.A = Rows(6, 6, {0, 1, 0, 0, 0, 0, -0.5, -0.0002, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, -0.00002, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, -2, -0.000002});
  t.B = Rows(6, 1, {1, 0, 1, 0, 1, 0});
  t.C = Rows(1, 6, {1, 0, 1, 0, 1, 0});
  t.D = Rows(1, 1, {0});
  const auto r = HinfNorm(t);
  EXPECT_NEAR(r.norm, 0.5000000001e6, 1.0);
  EXPECT_NEAR(r.frequency, 1.414213562, 1e-6);
  // A second-order lag: peak 1/(2ζ√(1 − ζ²)) at ω_n√(1 − 2ζ²).
  const double zeta = 0.2, wn = 3.0;
  StateSpace g{Rows(2, 2, {0, 1, -wn * wn, -2 * zeta * wn}), Rows(2, 1, {0, wn * wn}), Rows(1, 2, {1, 0}), Rows(1, 1, {0}), 0.0};
  const auto peak = HinfNorm(g);
  EXPECT_NEAR(peak.norm, 1.0 / (2 * zeta * std::sqrt(1 - zeta * zeta)), 1e-8);
  EXPECT_NEAR(peak.frequency, wn * std::sqrt(1 - 2 * zeta * zeta), 1e-5);
}

TEST(Hinf, MixedSensitivityOnAnIntegratingPlant) {
  // G = diag(1/s, 1/(s + 1)) · 1/(0.1 s + 1): an integrator in the first channel, like the
  // CE-150's azimuth. With T(0) = I there, γ ≥ W_T,1.
  StateSpace g;
  g.A = Rows(4, 4, {0, 1, 0, 0, 0, -10, 0, 0, 0, 0, -1, 1, 0, 0, 0, -10});
  g.B = Rows(4, 2, {0, 0, 10, 0, 0, 0, 0, 10});
  g.C = Rows(2, 4, {1, 0, 0, 0, 0, 0, 1, 0});
  g.D = MatrixXd::Zero(2, 2);
  MixedSensitivityWeights w;
  w.e_ss = Eigen::Vector2d(0.01, 0.01);
  w.omega_b = Eigen::Vector2d(0.5, 0.5);
  w.m_p = Eigen::Vector2d(2.0, 2.0);
  w.w_t = Eigen::Vector2d(1.5, 0.5);
  const GeneralizedPlant p = MixedSensitivityPlant(g, w);
  EXPECT_EQ(p.p.states(), 4 + 2 * 2);
  EXPECT_EQ(p.nw, 4);
  EXPECT_EQ(p.nz, 6);
  EXPECT_EQ(p.p.D.topLeftCorner(p.nz, p.nw).norm(), 0.0);  // strictly proper W_S: D11 = 0
  const HinfDesign d = DesignMixedSensitivity(p);
  std::printf("integrating plant: gamma_opt %.4f, design gamma %.4f, closed-loop norm %.4f, abscissa %.3g\n", d.gamma_opt, d.gamma,
              d.closed_loop_norm, d.closed_loop_abscissa);
  EXPECT_GE(d.gamma_opt, 1.5 * (1 - 1e-3));
  EXPECT_NEAR(d.gamma, 1.1 * d.gamma_opt, 1e-12);
  EXPECT_LT(d.closed_loop_abscissa, 0.0);
  EXPECT_LT(d.closed_loop_norm, d.gamma);
  // Just below γ_opt there is no admissible controller.
  EXPECT_FALSE(HinfController(p, 0.98 * d.gamma_opt).ok());

  // The exact (proper) W_S: D11 = 1/M_p from r to W_S e, and S(∞) = I forces γ ≥ 1/M_p too.
  w.rolloff = 0.0;
  const GeneralizedPlant exact = MixedSensitivityPlant(g, w);
  EXPECT_EQ(exact.p.states(), 4 + 2);
  EXPECT_DOUBLE_EQ(exact.p.D(0, 0), 0.5);
}

TEST(Hinf, BadInputsAreRefused) {
  StateSpace g{MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1), 0.0};
  MixedSensitivityWeights w;
  w.e_ss = Eigen::VectorXd::Constant(2, 0.01);  // two weights for one output
  w.omega_b = w.m_p = w.w_t = w.e_ss;
  EXPECT_THROW(MixedSensitivityPlant(g, w), std::invalid_argument);
  StateSpace integrator{MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1), 0.0};
  EXPECT_THROW(DcGain(integrator), std::invalid_argument);
}
