// TRMS T-B pinned to docs/models.md §1.1: f at the origin and at rest, the Jacobian at X = 0 against
// thesis eqs. 2.27–2.30, and the hover trim table.
#include "rotorlab/plants/trms.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rotorlab/control/integrators.hpp"
#include "rotorlab/control/numerical_jacobian.hpp"

using namespace rotorlab::plants::trms;

namespace {
std::array<double, kNumStates> F(const std::array<double, kNumStates>& x, const std::array<double, kNumInputs>& u, const TbParams& p = {}) {
  std::array<double, kNumStates> xdot{};
  DerivativeTB(x, u, xdot, p);
  return xdot;
}

rotorlab::control::Linearization JacobianAt(const Eigen::VectorXd& x, const Eigen::VectorXd& u, const TbParams& p = {}) {
  auto f = [&p](std::span<const double> xs, std::span<const double> us, std::span<double> xdot) noexcept { DerivativeTB(xs, us, xdot, p); };
  return rotorlab::control::NumericalJacobian(f, x, u);
}
}  // namespace

TEST(TrmsTB, OriginIsNotAnEquilibrium) {
  const auto xdot = F({}, {});
  // Gravity pulls the beam down at zero input: −9.1 · 9.81 · 0.0099 = −0.88378 rad/s².
  EXPECT_NEAR(xdot[kElRate], -9.1 * 9.81 * 0.0099, 1e-12);
  EXPECT_NEAR(xdot[kElRate], -0.88378, 5e-6);
  for (size_t i : {kAz, kEl, kAzRate, kTailDrive, kMainDrive}) EXPECT_EQ(xdot[i], 0.0) << "state " << i;
}

TEST(TrmsTB, RestEquilibriumAtMinus30Degrees) {
  const double rest = RestElevation({});
  EXPECT_NEAR(rest, -0.53250, 5e-5);
  std::array<double, kNumStates> x{};
  x[kEl] = rest;
  x[kAz] = 1.7;  // any azimuth
  for (double v : F(x, {})) EXPECT_NEAR(v, 0.0, 1e-15);
}

// Thesis 2.27–2.30 as reproduced in docs/models.md §1.1 (full 6×6 Jacobian at X = 0, u = 0).
TEST(TrmsTB, JacobianAtOriginMatchesThesis) {
  const auto lin = JacobianAt(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(2));
  const auto& A = lin.A;
  const auto& B = lin.B;
  constexpr double kTol = 2e-6;
  EXPECT_NEAR(A(kAz, kAzRate), 1.0, kTol);
  EXPECT_NEAR(A(kEl, kElRate), 1.0, kTol);
  EXPECT_NEAR(A(kAzRate, kAzRate), -0.097579, kTol);
  EXPECT_NEAR(A(kAzRate, kTailDrive), 1.150094, kTol);
  EXPECT_NEAR(A(kAzRate, kMainDrive), -0.267918, kTol);
  // a42 = −9.1·g·0.0168 = −1.4997528 exactly; the spec prints −1.499746 (its central differences).
  EXPECT_NEAR(A(kElRate, kEl), -9.1 * 9.81 * 0.0168, kTol);
  EXPECT_NEAR(A(kElRate, kEl), -1.499746, 1e-5);
  EXPECT_NEAR(A(kElRate, kElRate), -0.086450, kTol);
  EXPECT_NEAR(A(kElRate, kTailDrive), -2.365574, kTol);
  EXPECT_NEAR(A(kElRate, kMainDrive), 0.221841, kTol);
  EXPECT_NEAR(A(kTailDrive, kTailDrive), -2.602811, kTol);
  EXPECT_NEAR(A(kMainDrive, kMainDrive), -0.698324, kTol);
  EXPECT_NEAR(B(kAzRate, kMain), 0.267918, kTol);
  EXPECT_NEAR(B(kMainDrive, kMain), 0.698324, kTol);
  EXPECT_NEAR(B(kElRate, kTail), 2.365574, kTol);
  EXPECT_NEAR(B(kTailDrive, kTail), 2.602811, kTol);
  // Every other entry is zero.
  int nonzero = 0;
  for (Eigen::Index i = 0; i < 6; ++i)
    for (Eigen::Index j = 0; j < 6; ++j) nonzero += std::abs(A(i, j)) > 1e-9;
  EXPECT_EQ(nonzero, 11);
}

// The thesis' closed forms of the decoupled subsystems (2.27–2.30) agree with the numeric blocks to
// within the 0.153 rounding of a_v21 (docs/models.md: max |Δ| 1.25e-5 in Ah, 1.18e-3 in Av).
TEST(TrmsTB, DecoupledBlocksMatchClosedForms) {
  const TbParams p;
  const auto lin = JacobianAt(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(2), p);
  const double eg = p.e_kgm2 + p.g_kgm2;
  EXPECT_NEAR(lin.A(kAzRate, kAzRate), -p.k_h / eg, 1.3e-5);
  EXPECT_NEAR(lin.A(kAzRate, kTailDrive), 301.88 * p.l_t_m * p.s_f / eg, 1.3e-5);
  EXPECT_NEAR(lin.A(kElRate, kEl), -0.153 * p.gravity_mps2, 1.2e-3);
  EXPECT_NEAR(lin.A(kElRate, kElRate), -9.1 * p.k_v, 1.2e-3);
  EXPECT_NEAR(lin.A(kElRate, kMainDrive), 1114.65 * p.l_m_m * p.s_f, 1.2e-3);
  EXPECT_NEAR(lin.A(kTailDrive, kTailDrive), -1.0 / p.t_tr_s, 1e-9);
  EXPECT_NEAR(lin.A(kMainDrive, kMainDrive), -1.0 / p.t_mr_s, 1e-9);
}

TEST(TrmsTB, JacobianAtRestMatchesSpec) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  x[kEl] = RestElevation({});
  const auto lin = JacobianAt(x, Eigen::VectorXd::Zero(2));
  EXPECT_NEAR(lin.A(kAzRate, kAzRate), -0.125227, 2e-6);
  EXPECT_NEAR(lin.A(kAzRate, kTailDrive), 1.271597, 2e-6);
  EXPECT_NEAR(lin.A(kAzRate, kMainDrive), -0.296221, 2e-6);
  EXPECT_NEAR(lin.A(kElRate, kEl), -1.740784, 2e-6);
  EXPECT_NEAR(lin.B(kAzRate, kMain), 0.296221, 2e-6);
}

// The third point of §1.1: trim at el = 0 with the printed ω_m (u_v* = 0.4874). The slope of the
// main thrust along the trim curve makes a46 11× its value at the origin.
TEST(TrmsTB, JacobianAtPrintedTrimMatchesSpec) {
  TbParams p;
  p.printed_main_polynomial = true;
  const TrmsTB plant(p);
  std::array<double, kNumStates> x{};
  std::array<double, kNumInputs> u{};
  ASSERT_TRUE(plant.Trim(0.0, x, u).ok());
  EXPECT_NEAR(u[kMain], 0.4874, 6e-5);
  const auto lin = JacobianAt(Eigen::Map<Eigen::VectorXd>(x.data(), 6), Eigen::Map<Eigen::VectorXd>(u.data(), 2), p);
  EXPECT_NEAR(lin.A(kAzRate, kMainDrive), -0.11612, 2e-5);
  EXPECT_NEAR(lin.A(kElRate, kMainDrive), 2.51727, 2e-5);
  EXPECT_NEAR(lin.B(kAzRate, kMain), 0.11612, 2e-5);
  // The other entries equal their values at X = 0.
  const auto origin = JacobianAt(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(2), p);
  for (auto [i, j] : {std::pair{kAzRate, kAzRate}, {kAzRate, kTailDrive}, {kElRate, kEl}, {kElRate, kElRate}, {kElRate, kTailDrive}}) {
    EXPECT_NEAR(lin.A(i, j), origin.A(i, j), 1e-6) << i << "," << j;
  }
}

TEST(TrmsTB, TrimTableCorrectedPolynomial) {
  const TbParams p;
  const std::array<std::pair<double, double>, 8> table{{{-0.4, 0.2460}, {-0.2, 0.3719}, {0.0, 0.4789}, {0.2, 0.6025},
                                                       {0.3, 0.6929}, {0.4, 0.8220}, {0.5, 0.9003}, {0.6, 0.9398}}};
  for (const auto& [el, expected] : table) {
    const auto trim = MainTrimInput(el, p);
    ASSERT_TRUE(trim.ok()) << "el = " << el;
    EXPECT_NEAR(trim.value(), expected, 6e-5) << "el = " << el;
    std::array<double, kNumStates> x{};
    x[kEl] = el;
    x[kMainDrive] = trim.value();
    for (double v : F(x, {trim.value(), 0.0}, p)) EXPECT_NEAR(v, 0.0, 1e-9);
  }
}

TEST(TrmsTB, TrimTablePrintedPolynomialAndUnreachableTrim) {
  TbParams p;
  p.printed_main_polynomial = true;
  EXPECT_NEAR(MainTrimInput(0.0, p).value(), 0.4874, 6e-5);
  EXPECT_NEAR(MainTrimInput(0.3, p).value(), 0.8412, 6e-5);
  EXPECT_NEAR(MainTrimInput(0.5, p).value(), 0.9786, 6e-5);
  EXPECT_FALSE(MainTrimInput(0.6, p).ok());  // max reachable el ≈ 0.586 rad with |u| ≤ 1
  const TrmsTB plant(p);
  std::array<double, kNumStates> x{};
  std::array<double, kNumInputs> u{};
  const auto refused = plant.Trim(0.6, x, u);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error(), rotorlab::plants::TrimError::kUnreachable);
  EXPECT_EQ(plant.Trim(2.0, x, u).error(), rotorlab::plants::TrimError::kOutOfRange);
}

// D7: with elevation_zero = "rest" the encoder reads 0 at rest and the trim is asked in that frame.
TEST(TrmsTB, RestReferencedElevation) {
  TbParams p;
  p.elevation_offset_rad = -RestElevation(p);
  const TrmsTB plant(p);
  std::array<double, kNumStates> x{};
  plant.RestState(x);
  std::array<double, kNumOutputs> y{};
  plant.Output(x, y);
  EXPECT_NEAR(y[kElOut], 0.0, 1e-15);
  std::array<double, kNumInputs> u{};
  ASSERT_TRUE(plant.Trim(0.5325 + 0.3, x, u).ok());
  EXPECT_NEAR(x[kEl], 0.3, 1e-4);
  EXPECT_NEAR(u[kMain], 0.6929, 6e-5);
}

// PlaceAt moves the stopped coordinates until the outputs read what was asked, at rest, through
// the output's offset (the swap preflight's --from, the certificate's operating point).
TEST(TrmsTB, PlaceAtReadsBackTheOutputsThroughTheOffset) {
  TbParams p;
  p.elevation_offset_rad = -RestElevation(p);
  const TrmsTB plant(p);
  std::array<double, kNumStates> x{};
  std::array<double, kNumInputs> u{};
  ASSERT_TRUE(plant.Trim(0.2, x, u).ok());
  x[kAzRate] = 0.3;
  x[kElRate] = -0.2;
  const std::array<double, kNumOutputs> want{0.4, 0.25};
  plant.PlaceAt(want, x);
  std::array<double, kNumOutputs> y{};
  plant.Output(x, y);
  EXPECT_NEAR(y[kAzOut], 0.4, 1e-15);
  EXPECT_NEAR(y[kElOut], 0.25, 1e-15);
  EXPECT_NEAR(x[kEl], 0.25 - p.elevation_offset_rad, 1e-15) << "the state is the output less its offset";
  EXPECT_EQ(x[kAzRate], 0.0);
  EXPECT_EQ(x[kElRate], 0.0);
}

// D6: the S1 parameter set swaps the friction and rotor-inertia values.
TEST(TrmsTB, S1ParameterSet) {
  TbParams p;
  UseS1Parameters(p);
  EXPECT_EQ(p.k_h, 0.0095);
  EXPECT_EQ(p.k_v, 0.00545);
  EXPECT_EQ(p.j_mr_kgm2, 2.65e-5);
  EXPECT_EQ(p.j_tr_kgm2, 1.6543e-5);
  const auto lin = JacobianAt(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(2), p);
  EXPECT_NEAR(lin.A(kAzRate, kAzRate), -0.0095 / (p.e_kgm2 + p.g_kgm2), 1e-6);
}

// A disturbance torque enters each axis through its inertia.
TEST(TrmsTB, DisturbanceTorques) {
  const TbParams p;
  std::array<double, kNumStates> x{};
  std::array<double, kNumStates> base{}, pushed{};
  const std::array<double, kNumInputs> u{};
  const std::array<double, kNumDisturbances> d{0.01, 0.02};
  DerivativeTB(x, u, {}, base, p);
  DerivativeTB(x, u, d, pushed, p);
  EXPECT_NEAR(pushed[kAzRate] - base[kAzRate], 0.01 / (p.e_kgm2 + p.g_kgm2), 1e-12);
  EXPECT_NEAR(pushed[kElRate] - base[kElRate], 0.02 * p.inv_j_v, 1e-12);
}

TEST(TrmsTB, InputIsSaturated) {
  const auto at_limit = F({}, {1.0, -1.0});
  const auto beyond = F({}, {7.0, -3.0});
  for (size_t i = 0; i < kNumStates; ++i) EXPECT_EQ(at_limit[i], beyond[i]);
}

// Chapter-2 open-loop behaviour: at zero input the beam falls to rest; with the tail rotor on, the
// azimuth drifts without bound (an integrator).
TEST(TrmsTB, OpenLoopBehaviour) {
  TrmsTB plant;
  auto f = [&plant](std::span<const double> x, std::span<const double> u, std::span<double> xdot) noexcept { plant.Derivative(x, u, xdot); };
  std::array<double, kNumStates> x{};
  const std::array<double, kNumInputs> off{0.0, 0.0};
  for (int k = 0; k < 120000; ++k) rotorlab::control::Rk4Step(f, std::span<double>(x), off, 1e-3);
  EXPECT_NEAR(x[kEl], RestElevation({}), 2e-3);
  std::array<double, kNumStates> y{};
  const std::array<double, kNumInputs> tail_on{0.0, 0.2};
  double az_10s = 0.0;
  for (int k = 0; k < 40000; ++k) {
    rotorlab::control::Rk4Step(f, std::span<double>(y), tail_on, 1e-3);
    if (k == 9999) az_10s = y[kAz];
  }
  EXPECT_GT(az_10s, 1.0);
  EXPECT_GT(y[kAz], 3.0 * az_10s);  // still growing: no restoring torque on the azimuth

  // An open-loop elevation "step": the trim input of the printed ω_m for 0.2 rad, applied to the
  // corrected model. The beam settles, but at an offset: without feedback nothing corrects it.
  TbParams printed;
  printed.printed_main_polynomial = true;
  const double u_printed = MainTrimInput(0.2, printed).value();
  std::array<double, kNumStates> z{};
  z[kEl] = RestElevation({});
  const std::array<double, kNumInputs> step{u_printed, 0.0};
  for (int k = 0; k < 240000; ++k) rotorlab::control::Rk4Step(f, std::span<double>(z), step, 1e-3);  // ζ is small: 240 s
  EXPECT_LT(std::abs(z[kElRate]), 1e-3);
  EXPECT_GT(z[kEl] - 0.2, 0.03) << z[kEl];  // the corrected fit gives more thrust: it settles higher,
  EXPECT_NEAR(MainTrimInput(z[kEl], {}).value(), u_printed, 1e-4);  // where the corrected trim map says
}

// RK4 converges at fourth order: halving the step shrinks the error of a 5 s open-loop run about
// 16× (against a reference with a 16× smaller step).
TEST(TrmsTB, Rk4StepHalvingConvergence) {
  const TrmsTB plant;
  auto f = [&plant](std::span<const double> x, std::span<const double> u, std::span<double> xdot) noexcept { plant.Derivative(x, u, xdot); };
  const std::array<double, kNumInputs> u{0.7, 0.3};
  auto run = [&](double h) {
    std::array<double, kNumStates> x{};
    plant.RestState(x);
    const int steps = static_cast<int>(std::lround(5.0 / h));
    for (int k = 0; k < steps; ++k) rotorlab::control::Rk4Step(f, std::span<double>(x), u, h);
    return x;
  };
  const auto reference = run(0.02 / 64);
  auto error = [&](double h) {
    const auto x = run(h);
    double e = 0.0;
    for (size_t i = 0; i < kNumStates; ++i) e = std::max(e, std::abs(x[i] - reference[i]));
    return e;
  };
  const double e1 = error(0.02), e2 = error(0.01), e3 = error(0.005);
  EXPECT_GT(e1 / e2, 10.0) << e1 << " " << e2;
  EXPECT_LT(e1 / e2, 24.0);
  EXPECT_GT(e2 / e3, 10.0) << e2 << " " << e3;
  EXPECT_LT(e2 / e3, 24.0);
  EXPECT_LT(error(0.001), 1e-9);  // the simulator's 1 ms step
}
