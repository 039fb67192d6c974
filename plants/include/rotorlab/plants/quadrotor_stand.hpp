#pragma once
// The quadrotor's thrust stand, thesis §6.4 and Fig. 6.4 (docs/models.md §3.6): one of the four
// identical motors with its propeller, weighted down on an electronic balance, its speed read by a
// Hall-effect sensor. `[quadrotor] model = "stand"`. It shares the quadrotor's parameters (the same
// names, [quadrotor.nominal]/[quadrotor.scale]), so a table identified here is included as is by a
// flight deployment.
//
// State: the rotor speed w [rad/s], the first-order motor/ESC lag τ_m of the flight model.
// Input: the commanded speed w [rad/s], saturated to [0, Ω_max].
// Outputs: speed [rad/s] (the Hall sensor), lift = b w² [N] (the balance's differential reading),
// torque = d w² [N·m] (the reaction torque about the rotor's axis) [ASSUMPTION: the thesis does
// not say how it measured d; a torque arm on the same balance is the usual way].
// No disturbance inputs.

#include <algorithm>
#include <array>
#include <string_view>

#include "rotorlab/plants/plant.hpp"
#include "rotorlab/plants/plant_settings.hpp"
#include "rotorlab/plants/quadrotor.hpp"

namespace rotorlab::plants::quadrotor::stand {

enum StateIndex : size_t { kSpeed = 0, kNumStates };
enum OutputIndex : size_t { kSpeedOut = 0, kLiftOut, kTorqueOut, kNumOutputs };
inline constexpr size_t kNumInputs = 1;

/// The parameters the stand's equations use, by their [quadrotor.nominal] names, for
/// `rotorlab identify`: name, unit, member. Their values as the model's scalar type T are
/// StandCoefficients<T>, indexed by StandField.
enum StandField : size_t { kThrust = 0, kDrag, kMotorTau, kNumStandFields };
inline constexpr std::array<ParamField<QuadParams>, kNumStandFields> kStandFields{{
    {"b", "N s^2", &QuadParams::thrust_coeff},
    {"d", "N m s^2", &QuadParams::drag_coeff},
    {"motor_tau", "s", &QuadParams::motor_tau_s},
}};
template <typename T>
using StandCoefficients = std::array<T, kNumStandFields>;

/// Realtime-safe.
template <typename T>
StandCoefficients<T> StandCoefficientsOf(const QuadParams& p) noexcept {
  return ValuesOf<T>(kStandFields, p);
}

/// dw/dt = (clamp(u) − w) / τ_m for a state and parameter values of type T (double for the
/// simulator, a Ceres Jet for `rotorlab identify`). Realtime-safe.
template <typename T>
void DerivativeStandOf(const T* x, const double* u, T* xdot, const QuadParams& p, const StandCoefficients<T>& c, Evaluation mode) noexcept {
  const double command = mode.saturate_inputs ? std::clamp(u[0], 0.0, p.max_speed_radps) : u[0];
  xdot[kSpeed] = (command - x[kSpeed]) / c[kMotorTau];
}

/// Speed, lift b w|w| and torque d w|w| (signed, so that the map stays monotone if w < 0 in a
/// solver's trial). Realtime-safe.
template <typename T>
void StandOutputOf(const T* x, T* y, const StandCoefficients<T>& c) noexcept {
  const T& w = x[kSpeed];
  const T w_abs = w < T(0.0) ? -w : w;
  y[kSpeedOut] = w;
  y[kLiftOut] = c[kThrust] * w * w_abs;
  y[kTorqueOut] = c[kDrag] * w * w_abs;
}

class ThrustStand final : public NamedPlant<ThrustStand> {
 public:
  /// The lag must be on (motor_tau > 0): the outputs are functions of the state. The factory
  /// refuses 0 with a message.
  explicit ThrustStand(const QuadParams& params = {}) noexcept : params_(params) {}

  [[nodiscard]] std::string_view name() const noexcept override { return "quadrotor"; }
  [[nodiscard]] std::string_view description() const noexcept override {
    return "quadrotor thrust stand: one rotor on a balance (thesis 6.4, Fig. 6.4, docs/models.md 3.6)";
  }
  [[nodiscard]] std::string_view input_unit() const noexcept override { return "rad/s"; }
  void Evaluate(std::span<const double> x, std::span<const double> u, std::span<const double> /*d*/, std::span<double> xdot,
                Evaluation mode) const noexcept override {
    DerivativeStandOf(x.data(), u.data(), xdot.data(), params_, StandCoefficientsOf<double>(params_), mode);
  }
  void Output(std::span<const double> x, std::span<double> y) const noexcept override {
    StandOutputOf(x.data(), y.data(), StandCoefficientsOf<double>(params_));
  }
  [[nodiscard]] double input_min(size_t) const noexcept override { return 0.0; }
  [[nodiscard]] double input_max(size_t) const noexcept override { return params_.max_speed_radps; }
  void SafeInput(std::span<double> u) const noexcept override { u[0] = 0.0; }  // motor off
  void RestState(std::span<double> x) const noexcept override { x[kSpeed] = 0.0; }
  /// The speed is measured: the state is the measured speed.
  void PlaceAt(std::span<const double> y, std::span<double> x) const noexcept override { x[kSpeed] = y[kSpeedOut]; }
  [[nodiscard]] std::string_view trim_coordinate() const noexcept override { return "rotor speed"; }
  /// Running steadily at w* [rad/s] in [0, Ω_max].
  Status<TrimError> Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept override;
  [[nodiscard]] const QuadParams& params() const noexcept { return params_; }

  static constexpr std::array<std::string_view, kNumStates> kStateNames{"w"};
  static constexpr std::array<std::string_view, kNumInputs> kInputNames{"w"};
  static constexpr std::array<std::string_view, kNumOutputs> kOutputNames{"speed", "lift", "torque"};
  static constexpr std::array<std::string_view, kNumOutputs> kOutputUnits{"rad/s", "N", "N m"};
  static constexpr std::array<std::string_view, 0> kDisturbanceNames{};

 private:
  QuadParams params_;
};

}  // namespace rotorlab::plants::quadrotor::stand
