#include "rotorlab/plants/fastest_motion.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "rotorlab/control/integrators.hpp"

namespace rotorlab::plants {
namespace {

// Integrates the plant under one held input, tracking each output's peak |dy/dt| (finite
// differences of y over one step: the outputs are offsets of the states, so this is the state rate).
class Motion {
 public:
  Motion(const Plant& plant, double step_s) : plant_(plant), step_s_(step_s), x_(plant.num_states()), y_(plant.num_outputs()), prev_y_(plant.num_outputs()), peak_(plant.num_outputs(), 0.0) {
    plant_.RestState(x_);
    plant_.Output(x_, prev_y_);
  }
  void Hold(std::span<const double> u, double duration_s) {
    const auto f = [this](std::span<const double> x, std::span<const double> uu, std::span<double> xdot) noexcept { plant_.Derivative(x, uu, xdot); };
    const int steps = std::max(1, static_cast<int>(std::ceil(duration_s / step_s_ - 1e-9)));
    for (int k = 0; k < steps; ++k) {
      control::Rk4Step(f, std::span<double>(x_), u, step_s_);
      plant_.ApplyStops(x_);
      plant_.Output(x_, y_);
      for (size_t i = 0; i < y_.size(); ++i) peak_[i] = std::max(peak_[i], std::abs(y_[i] - prev_y_[i]) / step_s_);
      prev_y_ = y_;
    }
  }
  // Every input whose axis has a stop pushes along that axis' motion (bang-bang on the sign of its
  // rate, the most power a bounded input can put in: it pumps a pendulum up); the others hold `u`.
  void Pump(std::vector<double> u, double duration_s) {
    const int steps = static_cast<int>(std::ceil(duration_s / step_s_));
    std::vector<double> rate(y_.size(), 0.0);
    for (int k = 0; k < steps; ++k) {
      for (const MechanicalStop& stop : plant_.stops()) {
        const int a = plant_.axis_input(stop.output);
        if (a >= 0) u[static_cast<size_t>(a)] = rate[stop.output] >= 0.0 ? plant_.input_max(static_cast<size_t>(a)) : plant_.input_min(static_cast<size_t>(a));
      }
      const std::vector<double> before = prev_y_;
      Hold(u, step_s_);
      for (size_t i = 0; i < y_.size(); ++i) rate[i] = (y_[i] - before[i]) / step_s_;
    }
  }
  [[nodiscard]] const std::vector<double>& peak() const { return peak_; }

 private:
  const Plant& plant_;
  double step_s_;
  std::vector<double> x_, y_, prev_y_, peak_;
};

// Corner `index` of the input box: bit i chooses input i's maximum.
std::vector<double> Corner(const Plant& plant, size_t index) {
  std::vector<double> u(plant.num_inputs());
  for (size_t i = 0; i < u.size(); ++i) u[i] = (index >> i) & 1U ? plant.input_max(i) : plant.input_min(i);
  return u;
}

}  // namespace

std::vector<OutputSpeed> FastestStopToStopMotion(const Plant& plant, double phase_s, double step_s) {
  std::vector<OutputSpeed> out;
  if (plant.stops().empty()) return out;
  const size_t corners = size_t{1} << plant.num_inputs();
  std::vector<double> peak(plant.num_outputs(), 0.0);
  for (size_t first = 0; first < corners; ++first) {
    for (size_t second = 0; second < corners; ++second) {
      Motion m(plant, step_s);
      m.Hold(Corner(plant, first), phase_s);
      m.Hold(Corner(plant, second), phase_s);
      for (size_t i = 0; i < peak.size(); ++i) peak[i] = std::max(peak[i], m.peak()[i]);
    }
    Motion m(plant, step_s);
    m.Pump(Corner(plant, first), 10.0 * phase_s);
    for (size_t i = 0; i < peak.size(); ++i) peak[i] = std::max(peak[i], m.peak()[i]);
  }
  for (const MechanicalStop& stop : plant.stops()) out.push_back({stop.output, peak[stop.output]});
  return out;
}

std::vector<double> FastestRandomMotion(const Plant& plant, uint64_t seed, int switches, double step_s) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> corner(0, (size_t{1} << plant.num_inputs()) - 1);
  std::uniform_real_distribution<double> hold_s(0.05, 2.0);
  Motion m(plant, step_s);
  for (int k = 0; k < switches; ++k) m.Hold(Corner(plant, corner(rng)), hold_s(rng));
  return m.peak();
}

}  // namespace rotorlab::plants
