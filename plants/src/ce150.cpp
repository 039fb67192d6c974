#include "rotorlab/plants/ce150.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "model_terms.hpp"

namespace rotorlab::plants::ce150 {

using detail::InverseOddQuadratic;
using detail::OddQuadratic;

namespace {
constexpr double kMinSinElevation = 0.05;  // D13: floor of sin ψ in the full azimuth geometry

double GeometryFactor(double el, const Ce150Params& p) noexcept {
  return p.full_azimuth_geometry ? std::max(std::sin(el), kMinSinElevation) : 1.0;
}
}  // namespace

std::vector<NumberRef> ParameterRefs(Ce150Params& p) {
  return {{"a1", "-", &p.a1}, {"b1", "-", &p.b1},     {"a2", "-", &p.a2},       {"b2", "-", &p.b2},       {"a3", "-", &p.a3},
          {"b3", "-", &p.b3}, {"T1", "s", &p.t1_s},   {"T2", "s", &p.t2_s},     {"I", "-", &p.i},         {"I_az", "-", &p.i_az},
          {"B_el", "-", &p.b_el}, {"B_az", "-", &p.b_az}, {"K_G", "-", &p.k_g}, {"tau_g", "-", &p.tau_g}};
}

void DerivativeCE150(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                     const Ce150Params& p, Evaluation mode) noexcept {
  const double u_main = detail::Saturate(u[kMain], p.input_limit_mu, mode);
  const double u_tail = detail::Saturate(u[kTail], p.input_limit_mu, mode);
  const double el_torque = detail::DisturbanceOrZero(d, 0);
  const double az_torque = detail::DisturbanceOrZero(d, 1);
  const double el = x[kEl];
  const double w_main = x[kMainSpeed];
  const double w_tail = x[kTailSpeed];
  // D11: the literal reading divides by the printed I, I_φ; the reciprocal one multiplies.
  const double s_el = p.reciprocal_inertia ? p.i : 1.0 / p.i;
  const double geometry = GeometryFactor(el, p);
  const double s_az = (p.reciprocal_inertia ? p.i_az : 1.0 / p.i_az) / geometry;

  xdot[kEl] = x[kElRate];
  // 2.12b with the rotor speed in the gyroscopic term (D10) and its sign σ_G (D12).
  xdot[kElRate] = s_el * (OddQuadratic(p.a1, p.b1, w_main) - p.tau_g * std::sin(el) - p.b_el * x[kElRate] +
                          p.gyro_sign * p.k_g * x[kAzRate] * w_main * std::cos(el) + el_torque);
  xdot[kAz] = x[kAzRate];
  // 2.12d: tail torque against the main rotor's static reaction (D13 geometry optional).
  xdot[kAzRate] = s_az * (OddQuadratic(p.a2, p.b2, w_tail) * geometry - OddQuadratic(p.a3, p.b3, w_main) - p.b_az * x[kAzRate] + az_torque);
  xdot[kMainSpeed] = x[kMainAccel];
  xdot[kMainAccel] = (u_main - w_main - 2.0 * p.t1_s * x[kMainAccel]) / (p.t1_s * p.t1_s);
  xdot[kTailSpeed] = x[kTailAccel];
  xdot[kTailAccel] = (u_tail - w_tail - 2.0 * p.t2_s * x[kTailAccel]) / (p.t2_s * p.t2_s);
}

Ce150Trim TrimCE150(double elevation_rad, const Ce150Params& p) noexcept {
  Ce150Trim t{};
  t.main_mu = InverseOddQuadratic(p.a1, p.b1, p.tau_g * std::sin(elevation_rad));
  t.tail_mu = InverseOddQuadratic(p.a2, p.b2, OddQuadratic(p.a3, p.b3, t.main_mu) / GeometryFactor(elevation_rad, p));
  return t;
}

Status<TrimError> Ce150::Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept {
  if (!(coordinate >= 0.0 && coordinate <= std::numbers::pi)) return MakeErr(TrimError::kOutOfRange);
  const Ce150Trim t = TrimCE150(coordinate, params_);
  if (std::abs(t.main_mu) > params_.input_limit_mu || std::abs(t.tail_mu) > params_.input_limit_mu) return MakeErr(TrimError::kUnreachable);
  for (double& v : x) v = 0.0;
  x[kEl] = coordinate;
  x[kMainSpeed] = u[kMain] = t.main_mu;
  x[kTailSpeed] = u[kTail] = t.tail_mu;
  return {};
}

}  // namespace rotorlab::plants::ce150
