#pragma once
// A plant replaced by its linearization at an equilibrium (thesis eq. 2.16, Δẋ = A Δx + B Δu): the
// model the thesis simulated its Ch. 4 figures on. Built from any plant and a trim; the inputs are
// not saturated (limits ±kUnsaturatedLimit) and there are no stops, as the linear model has none.
// Disturbances enter as they do the nonlinear model at the trim. Output, names, the safe input and
// the trim solver are the nonlinear plant's (its equilibria at other points are not the linear
// model's: the trim is a starting point there, not an equilibrium).
// Construction is configuration time; Evaluate and the rest are realtime-safe (no allocation).

#include <memory>
#include <string>
#include <vector>

#include "rotorlab/plants/plant.hpp"

namespace rotorlab::plants {

class LinearizedPlant final : public Plant {
 public:
  /// The input limit of the linear model: large enough never to act.
  static constexpr double kUnsaturatedLimit = 1e3;

  /// Linearizes `plant` at its trim at `coordinate` (its trim_coordinate()).
  /// @throws std::invalid_argument if the plant has no trim there.
  LinearizedPlant(std::unique_ptr<Plant> plant, double coordinate);

  [[nodiscard]] std::string_view name() const noexcept override { return inner_->name(); }
  [[nodiscard]] std::string_view description() const noexcept override { return description_; }
  [[nodiscard]] std::span<const std::string_view> state_names() const noexcept override { return inner_->state_names(); }
  [[nodiscard]] std::span<const std::string_view> input_names() const noexcept override { return inner_->input_names(); }
  [[nodiscard]] std::span<const std::string_view> output_names() const noexcept override { return inner_->output_names(); }
  [[nodiscard]] std::span<const std::string_view> disturbance_names() const noexcept override { return inner_->disturbance_names(); }
  [[nodiscard]] std::string_view output_unit(size_t output) const noexcept override { return inner_->output_unit(output); }
  [[nodiscard]] std::string_view input_unit() const noexcept override { return inner_->input_unit(); }
  /// ẋ = A (x − x*) + B (u − u*) + [f(x*, u*, d) − f(x*, u*, 0)]; `mode` changes nothing (no
  /// saturation, no friction discontinuity in a linear model).
  void Evaluate(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                Evaluation mode) const noexcept override;
  void Output(std::span<const double> x, std::span<double> y) const noexcept override { inner_->Output(x, y); }
  [[nodiscard]] double input_min(size_t) const noexcept override { return -kUnsaturatedLimit; }
  [[nodiscard]] double input_max(size_t) const noexcept override { return kUnsaturatedLimit; }
  void SafeInput(std::span<double> u) const noexcept override { inner_->SafeInput(u); }
  void RestState(std::span<double> x) const noexcept override { inner_->RestState(x); }
  [[nodiscard]] int axis_input(size_t output) const noexcept override { return inner_->axis_input(output); }
  [[nodiscard]] std::string_view trim_coordinate() const noexcept override { return inner_->trim_coordinate(); }
  Status<TrimError> Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept override {
    return inner_->Trim(coordinate, x, u);
  }

  [[nodiscard]] std::span<const double> x_trim() const noexcept { return x_trim_; }
  [[nodiscard]] std::span<const double> u_trim() const noexcept { return u_trim_; }

 private:
  std::unique_ptr<Plant> inner_;
  std::string description_;
  std::vector<double> x_trim_, u_trim_, f_trim_;
  std::vector<double> a_, b_;  // row-major, n × n and n × m
};

}  // namespace rotorlab::plants
