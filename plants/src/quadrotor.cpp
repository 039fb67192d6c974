#include "rotorlab/plants/quadrotor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model_terms.hpp"

namespace rotorlab::plants::quadrotor {

std::vector<NumberRef> ParameterRefs(QuadParams& p) {
  return {{"m", "kg", &p.mass_kg},
          {"l", "m", &p.arm_m},
          {"b", "N s^2", &p.thrust_coeff},
          {"d", "N m s^2", &p.drag_coeff},
          {"J_r", "kg m^2", &p.rotor_inertia_kgm2},
          {"Ix", "kg m^2", &p.ix_kgm2},
          {"Iy", "kg m^2", &p.iy_kgm2},
          {"Iz", "kg m^2", &p.iz_kgm2},
          {"g", "m/s^2", &p.gravity_mps2},
          {"max_speed", "rad/s", &p.max_speed_radps},
          {"motor_tau", "s", &p.motor_tau_s, 0.0},  // 0 = ideal motors
          {"ground_stiffness", "N/m", &p.ground_stiffness_npm},
          {"ground_damping", "N s/m", &p.ground_damping_nspm}};
}

Wrench Mix(std::span<const double> w, const QuadParams& p) noexcept {
  const double s1 = w[0] * w[0], s2 = w[1] * w[1], s3 = w[2] * w[2], s4 = w[3] * w[3];
  return {p.thrust_coeff * (s1 + s2 + s3 + s4), p.thrust_coeff * (s2 - s4), p.thrust_coeff * (s3 - s1), p.drag_coeff * (s1 - s2 + s3 - s4)};
}

bool InverseMix(const Wrench& wr, std::span<double> w, const QuadParams& p) noexcept {
  const double b = p.thrust_coeff, d = p.drag_coeff;
  const double base = wr.thrust_n / (4.0 * b);
  const std::array<double, kNumRotors> squares{base - wr.pitch_n / (2.0 * b) + wr.yaw_nm / (4.0 * d),
                                               base + wr.roll_n / (2.0 * b) - wr.yaw_nm / (4.0 * d),
                                               base + wr.pitch_n / (2.0 * b) + wr.yaw_nm / (4.0 * d),
                                               base - wr.roll_n / (2.0 * b) - wr.yaw_nm / (4.0 * d)};
  const double max_square = p.max_speed_radps * p.max_speed_radps;
  bool clipped = false;
  for (size_t i = 0; i < kNumRotors; ++i) {
    const double sq = std::clamp(squares[i], 0.0, max_square);
    clipped = clipped || sq != squares[i];
    w[i] = std::sqrt(sq);
  }
  return clipped;
}

double HoverSpeed(const QuadParams& p) noexcept { return std::sqrt(p.mass_kg * p.gravity_mps2 / (4.0 * p.thrust_coeff)); }

void DerivativeQuad(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                    const QuadParams& p, Evaluation mode) noexcept {
  const double max_speed = mode.saturate_inputs ? p.max_speed_radps : std::numeric_limits<double>::infinity();
  const double min_speed = mode.saturate_inputs ? 0.0 : -std::numeric_limits<double>::infinity();
  std::array<double, kNumRotors> command{}, speed{};
  for (size_t i = 0; i < kNumRotors; ++i) command[i] = std::clamp(u[i], min_speed, max_speed);
  const bool lag = p.motor_tau_s > 0.0;
  for (size_t i = 0; i < kNumRotors; ++i) {
    speed[i] = lag ? x[kW1 + i] : command[i];
    xdot[kW1 + i] = lag ? (command[i] - x[kW1 + i]) / p.motor_tau_s : 0.0;
  }
  const Wrench wr = Mix(speed, p);
  const double net_rotor_speed = speed[1] + speed[3] - speed[0] - speed[2];  // Ω_r, eq. 6.2e
  const double roll = x[kRoll], pitch = x[kPitch], yaw = x[kYaw];
  const double roll_rate = x[kRollRate], pitch_rate = x[kPitchRate], yaw_rate = x[kYawRate];
  const double c_roll = std::cos(roll), s_roll = std::sin(roll), c_pitch = std::cos(pitch), s_pitch = std::sin(pitch);
  const double c_yaw = std::cos(yaw), s_yaw = std::sin(yaw);
  const double thrust_accel = wr.thrust_n / p.mass_kg;

  for (size_t i = 0; i < 6; ++i) xdot[i] = x[kXRate + i];
  xdot[kXRate] = (c_roll * s_pitch * c_yaw + s_roll * s_yaw) * thrust_accel;  // 6.1a
  xdot[kYRate] = (c_roll * s_pitch * s_yaw - s_roll * c_yaw) * thrust_accel;  // 6.1b
  xdot[kZRate] = -p.gravity_mps2 + c_roll * c_pitch * thrust_accel;             // 6.1c
  if (p.ground && x[kZ] < 0.0) {
    // Unilateral contact: the floor pushes, never pulls.
    xdot[kZRate] += std::max(0.0, -p.ground_stiffness_npm * x[kZ] - p.ground_damping_nspm * x[kZRate]) / p.mass_kg;
  }
  const double roll_torque = detail::DisturbanceOrZero(d, 0);
  const double pitch_torque = detail::DisturbanceOrZero(d, 1);
  const double yaw_torque = detail::DisturbanceOrZero(d, 2);
  xdot[kRollRate] = ((p.iy_kgm2 - p.iz_kgm2) / p.ix_kgm2) * pitch_rate * yaw_rate -
                    (p.rotor_inertia_kgm2 / p.ix_kgm2) * pitch_rate * net_rotor_speed + (p.arm_m * wr.roll_n + roll_torque) / p.ix_kgm2;
  xdot[kPitchRate] = ((p.iz_kgm2 - p.ix_kgm2) / p.iy_kgm2) * roll_rate * yaw_rate +
                     (p.rotor_inertia_kgm2 / p.iy_kgm2) * roll_rate * net_rotor_speed + (p.arm_m * wr.pitch_n + pitch_torque) / p.iy_kgm2;
  xdot[kYawRate] = ((p.ix_kgm2 - p.iy_kgm2) / p.iz_kgm2) * pitch_rate * roll_rate + (wr.yaw_nm + yaw_torque) / p.iz_kgm2;
}

void Quadrotor::RestState(std::span<double> x) const noexcept {
  for (double& v : x) v = 0.0;
  if (params_.ground) x[kZ] = -params_.mass_kg * params_.gravity_mps2 / params_.ground_stiffness_npm;
}

void Quadrotor::PlaceAt(std::span<const double> y, std::span<double> x) const noexcept {
  // The outputs are the pose (x, y, z, roll, pitch, yaw), in the order of the first six states.
  static_assert(kXOut == 0 && kYawOut == 5 && kX == 0 && kYaw == 5 && kXRate == 6 && kYawRate == 11);
  double now[kNumOutputs] = {};
  Output(x, now);
  for (size_t i = 0; i < kNumOutputs; ++i) {
    x[kX + i] += y[kXOut + i] - now[i];
    x[kXRate + i] = 0.0;
  }
}

Status<TrimError> Quadrotor::Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept {
  if (!(coordinate >= 0.0 && std::isfinite(coordinate))) return MakeErr(TrimError::kOutOfRange);
  const double hover = HoverSpeed(params_);
  if (hover > params_.max_speed_radps) return MakeErr(TrimError::kUnreachable);
  for (double& v : x) v = 0.0;
  x[kZ] = coordinate;
  for (size_t i = 0; i < kNumRotors; ++i) x[kW1 + i] = u[i] = hover;
  return {};
}

}  // namespace rotorlab::plants::quadrotor
