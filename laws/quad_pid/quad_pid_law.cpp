#include "quad_pid_law.hpp"

#include <algorithm>
#include <cmath>

namespace rotorlab::laws {

namespace quad = plants::quadrotor;

std::array<double, 4> QuadPidLaw::Errors(const Outputs& y, const Outputs& r, double dt_s) noexcept {
  std::array<double, 4> e{};
  for (size_t a = 0; a < 4; ++a) {
    const double measured = y[a + 2];  // z, roll, pitch, yaw
    double filtered = measured;
    if (filters_[a].t_lag_s() > 0.0) {
      if (primed_ && dt_s > 0.0) filtered = filters_[a].Update(measured, dt_s);
      else filters_[a].Reset(measured);  // a start: no step from a filter state of 0
    }
    e[a] = r[a + 2] - filtered;
  }
  return e;
}

void QuadPidLaw::Activate(const Outputs& y, const Outputs& r, const Speeds& u_last) noexcept {
  primed_ = false;
  const auto e = Errors(y, r, 0.0);  // unprimed: the filters start at y
  last_error_ = e;
  derivative_ = {};
  primed_ = true;
  integral_ = {};
  const auto& v = config_.vehicle;
  const quad::Wrench w = quad::Mix(u_last, v);
  const double weight = v.mass_kg * v.gravity_mps2;
  if (w.thrust_n < 0.5 * weight) return;  // on the ground: start from the feedforward
  const double tilt = std::max(std::cos(y[3]) * std::cos(y[4]), config_.min_tilt_factor);
  const std::array<double, 4> wanted{w.thrust_n * tilt - weight, w.roll_n, w.pitch_n, w.yaw_nm};
  for (size_t a = 0; a < 4; ++a) {
    if (config_.ki[a] != 0.0) integral_[a] = (wanted[a] - config_.kp[a] * e[a]) / config_.ki[a];
  }
}

QuadPidLaw::Speeds QuadPidLaw::Update(const Outputs& y, const Outputs& r, double dt_s) noexcept {
  const auto e = Errors(y, r, dt_s);
  std::array<double, 4> pid{};
  const double alpha = dt_s / (config_.derivative_tau_s + dt_s);  // first-order low-pass of the backward difference
  for (size_t a = 0; a < 4; ++a) {
    const double raw = primed_ ? (e[a] - last_error_[a]) / dt_s : 0.0;
    derivative_[a] += alpha * (raw - derivative_[a]);
    pid[a] = config_.kp[a] * e[a] + config_.ki[a] * integral_[a] + config_.kd[a] * derivative_[a];
  }
  last_error_ = e;
  primed_ = true;
  const auto& v = config_.vehicle;
  const double tilt = std::max(std::cos(y[3]) * std::cos(y[4]), config_.min_tilt_factor);
  const quad::Wrench wrench{(v.mass_kg * v.gravity_mps2 + pid[kZ]) / tilt, pid[kRoll], pid[kPitch], pid[kYaw]};
  Speeds speeds{};
  // Saturated if some rotor was clipped: then no integration (conditional anti-windup).
  const bool saturated = quad::InverseMix(wrench, speeds, v);
  for (size_t a = 0; a < 4; ++a) {
    if (!saturated && std::abs(e[a]) < config_.integrate_below[a]) integral_[a] += e[a] * dt_s;
  }
  return speeds;
}

}  // namespace rotorlab::laws
