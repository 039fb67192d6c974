#pragma once
// Discrete PID with a filtered derivative on the measurement and anti-windup.
//
//   u = u_ff + kp·e + i + d,   e = r − y
//   d: first-order filtered −kd·dy/dt, time constant tf [s] (backward Euler), so a setpoint step
//      does not kick the actuator;
//   i: integrates ki·e; anti-windup by conditional integration (stop integrating while the output
//      is saturated in the direction the error pushes) or by back-calculation with tracking time
//      constant tt [s] (Åström & Hägglund, "Advanced PID control", §3.5).
//
// Realtime-safe: Update() is noexcept, O(1), no allocation.

#include <cstdint>

namespace rotorlab::control {

enum class AntiWindup : uint8_t { kNone, kConditional, kBackCalculation };

struct PidGains {
  double kp = 0.0;          ///< [u/unit of e]
  double ki = 0.0;          ///< [u/(unit·s)]
  double kd = 0.0;          ///< [u·s/unit]
  double tf_s = 0.01;       ///< derivative filter time constant [s]
  double u_min = -1.0;      ///< output limits [u]
  double u_max = 1.0;
  AntiWindup anti_windup = AntiWindup::kConditional;
  double tt_s = 1.0;        ///< back-calculation tracking time constant [s]
};

class Pid {
 public:
  Pid() noexcept = default;
  explicit Pid(const PidGains& gains) noexcept : gains_(gains) {}

  /// Bumpless start: choose the integrator so that the first output equals u_now with the current
  /// measurement, and start the derivative filter at rest. With ki = 0 the integrator is zeroed
  /// instead (there is nothing to absorb the bump). Realtime-safe.
  void Reset(double reference, double measurement, double u_now, double u_feedforward) noexcept;

  /// One step of length dt_s [s] (clamped to > 0 by the caller). Returns the saturated output.
  /// Realtime-safe.
  double Update(double reference, double measurement, double u_feedforward, double dt_s) noexcept;

  [[nodiscard]] const PidGains& gains() const noexcept { return gains_; }
  void set_gains(const PidGains& gains) noexcept { gains_ = gains; }
  [[nodiscard]] double integrator() const noexcept { return integrator_; }

 private:
  PidGains gains_{};
  double integrator_ = 0.0;
  double derivative_ = 0.0;
  double last_measurement_ = 0.0;
  bool primed_ = false;
};

}  // namespace rotorlab::control
