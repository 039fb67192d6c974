#pragma once
// Quadrotor PID of thesis ch. 6 as docs/models.md §4.4 specifies it:
//   e• = r• − •  for z, roll φ, pitch θ, yaw ψ; PID with a low-pass-filtered backward-difference
//   derivative (τ_d) and conditional integration (|e| < ε and no rotor at its limit);
//   u1 = (m g + PID_z) / max(cos φ cos θ, 0.5)   [N]   (gravity feedforward divided, D22)
//   u2 = PID_φ, u3 = PID_θ [N], u4 = PID_ψ [N·m], then the inverse mixing of §3.3 to rotor speeds.
// Outputs of the rig: y = [x, y, z, roll, pitch, yaw]; references in the same order (x, y unused).
// Realtime-safe: Activate and Update (fixed arrays, no allocation).

#include <array>

#include "rotorlab/control/lead_lag.hpp"
#include "rotorlab/plants/quadrotor.hpp"

namespace rotorlab::laws {

struct QuadPidConfig {
  // Thesis gains (§4.4), per axis z, roll, pitch, yaw.
  std::array<double, 4> kp{5.0, 3.0, 3.0, 3.0};
  std::array<double, 4> ki{0.3, 0.5, 0.5, 0.5};
  std::array<double, 4> kd{0.5, 1.5, 1.5, 1.5};
  std::array<double, 4> integrate_below{0.3, 0.3, 0.3, 0.3};  ///< ε•: integrate only while |e| < ε [m, rad] [ASSUMPTION]
  double derivative_tau_s = 0.01;                             ///< τ_d [ASSUMPTION]
  /// First-order low-passes of the measured z, roll, pitch, yaw before the errors [s] (0: none, the
  /// thesis' law): a sonar's millimetres differentiated at 1 kHz shake every rotor.
  std::array<double, 4> filter_s{0.0, 0.0, 0.0, 0.0};
  double min_tilt_factor = 0.5;                               ///< floor of cos φ cos θ (D22)
  plants::quadrotor::QuadParams vehicle{};                    ///< m, g, b, d, l, Ω_max for feedforward and mixing
};

class QuadPidLaw {
 public:
  enum Axis : size_t { kZ = 0, kRoll = 1, kPitch = 2, kYaw = 3 };
  using Outputs = std::array<double, 6>;  ///< x, y, z, roll, pitch, yaw
  using Speeds = std::array<double, 4>;   ///< rotor speed commands [rad/s]

  explicit QuadPidLaw(const QuadPidConfig& config) noexcept : config_(config) {
    for (size_t a = 0; a < 4; ++a) filters_[a] = control::LeadLag(0.0, config.filter_s[a]);
  }

  /// Bumpless when airborne (the integrators take over the last command's wrench); from the
  /// ground (thrust below half the weight) the integrators start at zero and the gravity
  /// feedforward lifts. Realtime-safe.
  void Activate(const Outputs& y, const Outputs& r, const Speeds& u_last) noexcept;
  /// One step of dt_s [s]. Realtime-safe.
  Speeds Update(const Outputs& y, const Outputs& r, double dt_s) noexcept;

  [[nodiscard]] const QuadPidConfig& config() const noexcept { return config_; }

 private:
  // The errors of the filtered measurements (reset to y on the first call after Activate).
  std::array<double, 4> Errors(const Outputs& y, const Outputs& r, double dt_s) noexcept;
  QuadPidConfig config_;
  std::array<double, 4> integral_{}, derivative_{}, last_error_{};
  std::array<control::LeadLag, 4> filters_{};
  bool primed_ = false;
};

}  // namespace rotorlab::laws
