#pragma once
// A rig's nonlinear model as a pure function ẋ = f(x, u) with named states, inputs and outputs,
// input limits and a safe output (design.md §2, model-spec §6).
//
// Realtime-safe: every noexcept member (the simulator integrates through them every step).
// Construction is configuration time.

#include <cstddef>
#include <span>
#include <string_view>

namespace rotorlab::plants {

class Plant {
 public:
  virtual ~Plant() = default;

  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
  [[nodiscard]] virtual std::span<const std::string_view> state_names() const noexcept = 0;
  [[nodiscard]] virtual std::span<const std::string_view> input_names() const noexcept = 0;
  [[nodiscard]] virtual std::span<const std::string_view> output_names() const noexcept = 0;
  [[nodiscard]] size_t num_states() const noexcept { return state_names().size(); }
  [[nodiscard]] size_t num_inputs() const noexcept { return input_names().size(); }
  [[nodiscard]] size_t num_outputs() const noexcept { return output_names().size(); }

  /// ẋ = f(x, u). The input is saturated to the limits first, as the drive electronics do.
  virtual void Derivative(std::span<const double> x, std::span<const double> u, std::span<double> xdot) const noexcept = 0;
  /// y = h(x): what the sensors measure.
  virtual void Output(std::span<const double> x, std::span<double> y) const noexcept = 0;
  [[nodiscard]] virtual double input_min(size_t i) const noexcept = 0;
  [[nodiscard]] virtual double input_max(size_t i) const noexcept = 0;
  /// The rig's safe output: what a driver applies when commands stop (motors off for the TRMS).
  virtual void SafeInput(std::span<double> u) const noexcept = 0;
  /// Where the rig rests with the safe output applied: the simulator's default initial state.
  virtual void RestState(std::span<double> x) const noexcept = 0;
};

}  // namespace rotorlab::plants
