// The estimator against a truth it is not told (ident/estimator.hpp): TRMS T-B runs simulated here
// with k_v and T_mr scaled, sensor noise added, and the deployment's values as the start. The
// estimates land within a few per cent and within their own 95 % intervals; the fits are high; a
// parameter the plant does not have and a plant without a model are refused by name. The
// quadrotor's thrust stand: its rotor's b, d and lag from a staircase, from guesses.
#include "rotorlab/ident/estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/control/excitation.hpp"
#include "rotorlab/control/integrators.hpp"
#include "rotorlab/plants/quadrotor_stand.hpp"
#include "rotorlab/plants/trms.hpp"

namespace trms = rotorlab::plants::trms;
using rotorlab::ident::EstimatorOptions;
using rotorlab::ident::Identify;
using rotorlab::ident::Recording;

namespace {

// An open-loop run of the truth at 1 kHz from hover at 0.2 rad: the trim plus a PRBS on each input
// (the elevation is excited through the main rotor, the azimuth through the tail), y with noise.
Recording Simulate(const trms::TbParams& truth, uint64_t seed, double seconds, double noise) {
  const trms::TrmsTB plant(truth);
  std::array<double, trms::kNumStates> x{};
  std::array<double, trms::kNumInputs> trim{};
  EXPECT_TRUE(plant.Trim(0.2, x, trim).ok());
  rotorlab::control::ExcitationSpec spec;
  spec.kind = rotorlab::control::ExcitationKind::kPrbs;
  spec.amplitude = 0.08;
  spec.duration_s = seconds;
  spec.band_hi_hz = 1.0;
  spec.seed = seed;
  const rotorlab::control::ExcitationSignal main_x(spec, 1e-3);
  spec.seed = seed + 100;
  spec.amplitude = 0.05;
  const rotorlab::control::ExcitationSignal tail_x(spec, 1e-3);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  Recording r;
  r.path = "synthetic-" + std::to_string(seed);
  r.period_s = 1e-3;
  r.u.assign(2, {});
  r.y.assign(2, {});
  for (size_t k = 0; k < static_cast<size_t>(seconds * 1000); ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    // A weak proportional hold on the azimuth keeps it from drifting away (data from a rig in
    // closed loop look the same to the estimator: it takes the recorded input as given).
    const double u[2] = {trim[0] + main_x.At(t), std::clamp(-0.5 * x[trms::kAz] - 0.3 * x[trms::kAzRate] + tail_x.At(t), -1.0, 1.0)};
    double y[2];
    plant.Output(x, y);
    r.t_s.push_back(t);
    for (int o = 0; o < 2; ++o) r.y[o].push_back(y[o] + noise * n01(rng));
    for (int i = 0; i < 2; ++i) r.u[i].push_back(u[i]);
    auto f = [&](std::span<const double> xs, std::span<const double> us, std::span<double> xdot) noexcept { trms::DerivativeTB(xs, us, xdot, truth); };
    rotorlab::control::Rk4Step(f, std::span<double>(x.data(), x.size()), std::span<const double>(u, 2), 1e-3);
  }
  return r;
}

rotorlab::config::Deployment Deployment() { return rotorlab::config::LoadDeployment(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-sim.toml"); }

}  // namespace

TEST(Estimator, FindsScaledParametersWithinTheirIntervals) {
  trms::TbParams truth;
  truth.k_v *= 1.3;
  truth.t_mr_s *= 0.8;
  const Recording run = Simulate(truth, 1, 40.0, 5e-4), held_out = Simulate(truth, 2, 20.0, 5e-4);
  EstimatorOptions options;
  options.parameters = {"k_v", "T_mr"};
  const auto result = Identify(Deployment(), {run}, {held_out}, options);
  ASSERT_EQ(result.parameters.size(), 2U);
  const double truth_scale[2] = {1.3, 0.8};
  for (size_t i = 0; i < 2; ++i) {
    const auto& p = result.parameters[i];
    std::printf("%s: %.6g (scale %.4f, truth %.2f), stderr %.3g, 95 %% [%.6g, %.6g]\n", p.name.c_str(), p.value, p.scale, truth_scale[i], p.stderr_value,
                p.ci95_lo, p.ci95_hi);
    EXPECT_NEAR(p.scale, truth_scale[i], 0.03 * truth_scale[i]) << p.name;
    EXPECT_GT(p.stderr_value, 0.0);
    EXPECT_LE(p.ci95_lo, p.nominal * truth_scale[i] * 1.0000001) << p.name;
    EXPECT_GE(p.ci95_hi, p.nominal * truth_scale[i] * 0.9999999) << p.name;
  }
  for (size_t o = 0; o < 2; ++o) {
    std::printf("%s: fit %.2f %% (validation %.2f %%), whiteness max |r| %.3f (bound %.3f)\n", result.outputs[o].c_str(), result.fit_percent[o],
                result.validation_fit_percent[o], result.tests[o].whiteness.max_abs, result.tests[o].whiteness.bound);
    EXPECT_GT(result.fit_percent[o], 90.0);
    EXPECT_GT(result.validation_fit_percent[o], 90.0);
  }
}

TEST(Estimator, RefusesWhatItCannotEstimate) {
  const Recording run = Simulate({}, 3, 2.0, 0.0);
  EstimatorOptions options;
  options.parameters = {"k_q"};
  try {
    (void)Identify(Deployment(), {run}, {}, options);
    FAIL() << "an unknown parameter was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no parameter 'k_q' (l_m, l_t, k_v"), std::string::npos) << e.what();
  }
  options.parameters = {"k_v", "k_v"};
  EXPECT_THROW((void)Identify(Deployment(), {run}, {}, options), std::invalid_argument);
  auto ce150 = rotorlab::config::LoadDeployment(std::string(ROTORLAB_SOURCE_DIR) + "/config/ce150-lmn.toml");
  options.parameters = {"I"};
  try {
    (void)Identify(ce150, {run}, {}, options);
    FAIL() << "a plant without a model for estimation was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has no model for estimation yet"), std::string::npos) << e.what();
  }
}

namespace {

namespace quad = rotorlab::plants::quadrotor;

// The thrust stand's staircase (config/quad-stand.toml's speeds, 1 s each) at 200 Hz, the truth
// integrated with RK4 at 1 ms, the three outputs with white noise.
Recording StandRun(const quad::QuadParams& truth, uint64_t seed) {
  const quad::stand::ThrustStand plant(truth);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  const double sigma[3] = {2.0, 0.01, 0.0002};
  Recording r;
  r.path = "stand-" + std::to_string(seed);
  r.period_s = 0.005;
  r.u.assign(1, {});
  r.y.assign(3, {});
  double x[1] = {0.0};
  for (size_t k = 0; k < 23 * 200; ++k) {
    const size_t level = k / 200;  // 0, 150 ... 1150 ... 150 rad/s
    const double u = level == 0 ? 0.0 : level <= 11 ? 50.0 + 100.0 * static_cast<double>(level) : 1150.0 - 100.0 * static_cast<double>(level - 11);
    double y[3];
    plant.Output(x, y);
    r.t_s.push_back(0.005 * static_cast<double>(k));
    r.u[0].push_back(u);
    for (int o = 0; o < 3; ++o) r.y[o].push_back(y[o] + sigma[o] * n01(rng));
    auto f = [&](std::span<const double> xs, std::span<const double> us, std::span<double> xdot) noexcept { plant.Derivative(xs, us, xdot); };
    for (int s = 0; s < 5; ++s) rotorlab::control::Rk4Step(f, std::span<double>(x, 1), std::span<const double>(&u, 1), 1e-3);
  }
  return r;
}

}  // namespace

TEST(Estimator, TheThrustStandsRotorFromItsStaircase) {
  quad::QuadParams truth;  // Table 6.1's b and d, the 30 ms lag
  const auto stand = rotorlab::config::LoadDeployment(std::string(ROTORLAB_SOURCE_DIR) + "/config/quad-stand.toml");  // starts from guesses
  EstimatorOptions options;
  options.parameters = {"b", "d", "motor_tau"};
  const auto result = Identify(stand, {StandRun(truth, 7)}, {StandRun(truth, 8)}, options);
  const double want[3] = {truth.thrust_coeff, truth.drag_coeff, truth.motor_tau_s};
  for (size_t i = 0; i < 3; ++i) {
    const auto& p = result.parameters[i];
    std::printf("%s: %.6g (from %.4g; truth %.4g), 95 %% [%.6g, %.6g]\n", p.name.c_str(), p.value, p.nominal, want[i], p.ci95_lo, p.ci95_hi);
    EXPECT_NEAR(p.value, want[i], 0.01 * want[i]) << p.name;
    EXPECT_NE(p.nominal, want[i]) << p.name << ": the deployment should start elsewhere";
  }
  ASSERT_EQ(result.outputs, (std::vector<std::string>{"speed", "lift", "torque"}));
  for (size_t o = 0; o < 3; ++o) {
    EXPECT_GT(result.fit_percent[o], 95.0) << result.outputs[o];
    EXPECT_GT(result.validation_fit_percent[o], 95.0) << result.outputs[o];
  }
}
