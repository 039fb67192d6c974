#include "rotorlab/control/pid.hpp"

#include <algorithm>

namespace rotorlab::control {

void Pid::Reset(double reference, double measurement, double u_now, double u_feedforward) noexcept {
  derivative_ = 0.0;
  last_measurement_ = measurement;
  primed_ = true;
  // Without integral action there is no state to absorb the difference, and a frozen offset would
  // be worse than a one-cycle bump.
  if (gains_.ki == 0.0) {
    integrator_ = 0.0;
    return;
  }
  const double e = reference - measurement;
  integrator_ = std::clamp(u_now, gains_.u_min, gains_.u_max) - u_feedforward - gains_.kp * e;
}

double Pid::Update(double reference, double measurement, double u_feedforward, double dt_s) noexcept {
  if (!primed_) {
    last_measurement_ = measurement;
    primed_ = true;
  }
  const double e = reference - measurement;
  // Filtered derivative of −y (backward Euler of d/dt · 1/(tf s + 1)).
  const double dy = (measurement - last_measurement_) / dt_s;
  const double alpha = dt_s / (gains_.tf_s + dt_s);
  derivative_ += alpha * (-gains_.kd * dy - derivative_);
  last_measurement_ = measurement;

  const double unsaturated = u_feedforward + gains_.kp * e + integrator_ + derivative_;
  const double u = std::clamp(unsaturated, gains_.u_min, gains_.u_max);

  switch (gains_.anti_windup) {
    case AntiWindup::kNone:
      integrator_ += gains_.ki * e * dt_s;
      break;
    case AntiWindup::kConditional: {
      // Integrate only if it does not push further into the active limit.
      const bool pushing_up = u >= gains_.u_max && e * gains_.ki > 0.0;
      const bool pushing_down = u <= gains_.u_min && e * gains_.ki < 0.0;
      if (!pushing_up && !pushing_down) integrator_ += gains_.ki * e * dt_s;
      break;
    }
    case AntiWindup::kBackCalculation:
      integrator_ += (gains_.ki * e + (u - unsaturated) / gains_.tt_s) * dt_s;
      break;
  }
  return u;
}

}  // namespace rotorlab::control
