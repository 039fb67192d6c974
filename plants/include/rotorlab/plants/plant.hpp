#pragma once
// A rig's nonlinear model ẋ = f(x, u, d; p) with named states, inputs, outputs and disturbance
// inputs, input limits, a safe output, a rest state and a trim solver (docs/architecture.md §2, docs/models.md §6).
// The parameters p are fixed at construction (nominal values times their scales).
//
// Realtime-safe: every noexcept member (the simulator integrates through them every step).
// Construction is configuration time.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>
#include <string_view>

#include "rotorlab/common/result.hpp"
#include "rotorlab/common/signal_limits.hpp"

namespace rotorlab::plants {

/// How f is evaluated. The simulator uses the defaults. Linearization uses kJacobian: no input
/// saturation and no discontinuous friction (docs/models.md §0: sign terms are left out of every
/// Jacobian), so that it is the derivative of the smooth model at any point.
struct Evaluation {
  bool saturate_inputs = true;
  bool coulomb_friction = true;
};
inline constexpr Evaluation kSimulation{};
inline constexpr Evaluation kJacobian{false, false};

enum class TrimError : uint8_t {
  kUnreachable,  ///< no input within the limits holds the plant there
  kOutOfRange,   ///< the operating point is outside the model's domain
};

/// A mechanical stop: the coordinate `position_state` cannot leave [min, max] [state units]. The
/// contact is inelastic: at a stop, the rate state's component into it is zeroed. `output` is the
/// output that measures the coordinate (for the envelope derived from the stops). `max_speed` is
/// the model's speed bound for the coordinate [state units/s]: no motion under any input within
/// the limits is faster (plants_unit_tests search for the fastest with a margin), so a measured
/// rate beyond it is a sensor fault or a model that no longer fits the rig.
struct MechanicalStop {
  size_t position_state;
  size_t rate_state;
  size_t output;
  double min, max;
  double max_speed;
};

class Plant {
 public:
  virtual ~Plant() = default;

  /// The configured plant name ("trms", "ce150", "quadrotor").
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
  /// One line naming the model and its variant, e.g. "TRMS 33-949, model T-B (thesis 2.21-2.24)".
  [[nodiscard]] virtual std::string_view description() const noexcept = 0;
  [[nodiscard]] virtual std::span<const std::string_view> state_names() const noexcept = 0;
  [[nodiscard]] virtual std::span<const std::string_view> input_names() const noexcept = 0;
  [[nodiscard]] virtual std::span<const std::string_view> output_names() const noexcept = 0;
  /// External torques/forces the simulator may apply (scheduled disturbances), with units in the name.
  [[nodiscard]] virtual std::span<const std::string_view> disturbance_names() const noexcept = 0;
  /// The unit of output i ("rad", "m").
  [[nodiscard]] virtual std::string_view output_unit(size_t output) const noexcept = 0;
  /// The unit of every input ("drive units", "V", "MU", "rad/s").
  [[nodiscard]] virtual std::string_view input_unit() const noexcept = 0;
  [[nodiscard]] size_t num_states() const noexcept { return state_names().size(); }
  [[nodiscard]] size_t num_inputs() const noexcept { return input_names().size(); }
  [[nodiscard]] size_t num_outputs() const noexcept { return output_names().size(); }
  [[nodiscard]] size_t num_disturbances() const noexcept { return disturbance_names().size(); }

  /// ẋ = f(x, u, d). An empty d means no disturbance. With kSimulation the input is saturated to
  /// the limits first, as the drive electronics do.
  virtual void Evaluate(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                        Evaluation mode) const noexcept = 0;
  void Derivative(std::span<const double> x, std::span<const double> u, std::span<double> xdot) const noexcept {
    Evaluate(x, u, {}, xdot, kSimulation);
  }
  /// y = h(x): what the sensors measure.
  virtual void Output(std::span<const double> x, std::span<double> y) const noexcept = 0;
  [[nodiscard]] virtual double input_min(size_t i) const noexcept = 0;
  [[nodiscard]] virtual double input_max(size_t i) const noexcept = 0;
  /// The rig's safe output: what a driver applies when commands stop (motors off).
  virtual void SafeInput(std::span<double> u) const noexcept = 0;
  /// Where the rig rests with the safe output applied: the simulator's default initial state.
  virtual void RestState(std::span<double> x) const noexcept = 0;

  /// The rig's mechanical stops (none unless the model declares them: docs/plants.md).
  [[nodiscard]] virtual std::span<const MechanicalStop> stops() const noexcept { return {}; }
  /// Hold a state inside the stops after an integration step (the simulator calls it after each).
  void ApplyStops(std::span<double> x) const noexcept {
    for (const MechanicalStop& s : stops()) {
      double& position = x[s.position_state];
      double& rate = x[s.rate_state];
      if (position <= s.min) {
        position = s.min;
        if (rate < 0.0) rate = 0.0;
      } else if (position >= s.max) {
        position = s.max;
        if (rate > 0.0) rate = 0.0;
      }
    }
  }

  /// Move a state `x` (a trim, say) to the outputs `y`: every coordinate an output measures
  /// directly moves until that output reads y, at rest (the stops' coordinates; the quadrotor's
  /// pose), through Output, so an output's offset (the TRMS' elevation_zero = "rest") is kept.
  /// The swap preflight starts its simulation so from the rig's last measured outputs, the
  /// certificate linearizes so at the reference. Realtime-safe.
  virtual void PlaceAt(std::span<const double> y, std::span<double> x) const noexcept {
    double now[kMaxSignals] = {};
    Output(x, std::span<double>(now, num_outputs()));
    for (const MechanicalStop& s : stops()) {
      x[s.position_state] += y[s.output] - now[s.output];
      x[s.rate_state] = 0.0;
    }
  }

  /// The input that mainly drives an output (the TRMS elevation: the main rotor), for per-axis
  /// effort figures; −1 when every input acts on it together (the quadrotor's rotors).
  [[nodiscard]] virtual int axis_input(size_t output) const noexcept = 0;

  /// The coordinate the trim solver is parameterised by ("elevation" [rad] or "altitude" [m]).
  [[nodiscard]] virtual std::string_view trim_coordinate() const noexcept = 0;
  /// An equilibrium (x*, u*) with f(x*, u*) = 0 at the given value of trim_coordinate().
  /// Realtime-safe (bounded iterations), though callers use it at configuration time.
  virtual Status<TrimError> Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept = 0;
};

/// The name accessors of a plant whose class declares them as static constexpr arrays
/// kStateNames, kInputNames, kOutputNames and kDisturbanceNames.
template <typename Model>
class NamedPlant : public Plant {
 public:
  [[nodiscard]] std::span<const std::string_view> state_names() const noexcept final { return Model::kStateNames; }
  [[nodiscard]] std::span<const std::string_view> input_names() const noexcept final { return Model::kInputNames; }
  [[nodiscard]] std::span<const std::string_view> output_names() const noexcept final { return Model::kOutputNames; }
  [[nodiscard]] std::span<const std::string_view> disturbance_names() const noexcept final { return Model::kDisturbanceNames; }
  /// From Model::kOutputUnits (one entry per output).
  [[nodiscard]] std::string_view output_unit(size_t output) const noexcept final {
    return output < Model::kOutputUnits.size() ? Model::kOutputUnits[output] : std::string_view{};
  }
  /// From Model::kAxisInputs (one entry per output) if it declares one.
  [[nodiscard]] int axis_input(size_t output) const noexcept final {
    if constexpr (requires { Model::kAxisInputs; }) {
      return output < Model::kAxisInputs.size() ? Model::kAxisInputs[output] : -1;
    } else {
      return -1;
    }
  }
};

/// A stop's range and speed bound in its output's units (the outputs are offsets of their
/// coordinates, so the stop ends map to the range's ends and rates are equal). Not realtime-safe.
struct OutputRange {
  size_t output;
  double min, max;
  double max_speed;  ///< [output units/s]
};
std::vector<OutputRange> StopRanges(const Plant& plant);

/// "name[unit]" of every output ("az[rad]", …) and input ("main[drive units]", …): the labels of
/// record headers, Status and the monitors. Not realtime-safe.
std::vector<std::string> OutputLabels(const Plant& plant);
std::vector<std::string> InputLabels(const Plant& plant);

}  // namespace rotorlab::plants
