#pragma once
// First-order lead/lag compensator C(s) = (t_lead s + 1) / (t_lag s + 1), discretized by Tustin
// at the step given on each call. Used to cancel a known stable actuator lag (e.g. the TRMS main
// motor, T_mr = 1.432 s) so that a PD/PID sees a faster plant. Unit DC gain.
// Realtime-safe: noexcept, O(1), no allocation.

namespace rotorlab::control {

class LeadLag {
 public:
  LeadLag() noexcept = default;
  LeadLag(double t_lead_s, double t_lag_s) noexcept : t_lead_s_(t_lead_s), t_lag_s_(t_lag_s) {}

  /// Start in steady state at input = output = value (bumpless). Realtime-safe.
  void Reset(double value) noexcept {
    last_in_ = value;
    last_out_ = value;
  }

  /// One Tustin step of dt_s [s]. Realtime-safe.
  double Update(double in, double dt_s) noexcept {
    // (t_lag s + 1) y = (t_lead s + 1) x with s ≈ (2/dt)(z − 1)/(z + 1).
    const double a = 2.0 * t_lag_s_ / dt_s;
    const double b = 2.0 * t_lead_s_ / dt_s;
    const double out = ((b + 1.0) * in + (1.0 - b) * last_in_ - (1.0 - a) * last_out_) / (a + 1.0);
    last_in_ = in;
    last_out_ = out;
    return out;
  }

  [[nodiscard]] double t_lead_s() const noexcept { return t_lead_s_; }
  [[nodiscard]] double t_lag_s() const noexcept { return t_lag_s_; }

 private:
  double t_lead_s_ = 0.0;
  double t_lag_s_ = 0.0;
  double last_in_ = 0.0;
  double last_out_ = 0.0;
};

}  // namespace rotorlab::control
