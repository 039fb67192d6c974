#pragma once
// Open loop (thesis §2.2, §2.4: the plants' step responses): the inputs follow a schedule of
// steps, whatever the outputs do. Step k holds `inputs[k]` from `times_s[k]` until the next step;
// before the first step the inputs are the first step's.
// Realtime-safe: At (no allocation; a step is found by moving one index, monotone time).

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace rotorlab::laws {

struct InputScheduleConfig {
  std::vector<double> times_s;  ///< step times, strictly increasing, ≥ 0 [s]
  std::vector<double> inputs;   ///< one row of n_inputs values per step, row after row [input units]
  size_t n_inputs = 0;
};

class InputSchedule {
 public:
  /// @throws std::invalid_argument (not realtime-safe): no step, times not increasing or negative,
  /// or `inputs` not one row of n_inputs per step.
  explicit InputSchedule(InputScheduleConfig config) : config_(std::move(config)) {
    const auto& c = config_;
    if (c.n_inputs == 0) throw std::invalid_argument("open loop: the rig has no inputs");
    if (c.times_s.empty()) throw std::invalid_argument("open loop: 'times' needs at least one step");
    for (size_t k = 0; k < c.times_s.size(); ++k) {
      if (c.times_s[k] < 0 || (k > 0 && !(c.times_s[k] > c.times_s[k - 1]))) {
        throw std::invalid_argument("open loop: 'times' must be non-negative and strictly increasing");
      }
    }
    if (c.inputs.size() != c.times_s.size() * c.n_inputs) {
      throw std::invalid_argument("open loop: 'inputs' needs " + std::to_string(c.n_inputs) + " values per step (" +
                                  std::to_string(c.times_s.size() * c.n_inputs) + " for " + std::to_string(c.times_s.size()) +
                                  " steps), it has " + std::to_string(c.inputs.size()));
    }
  }

  /// The inputs at time t_s [s] (n_inputs values). Time that goes back restarts the search.
  [[nodiscard]] std::span<const double> At(double t_s) noexcept {
    const auto& times = config_.times_s;
    if (step_ > 0 && t_s < times[step_]) step_ = 0;
    while (step_ + 1 < times.size() && t_s >= times[step_ + 1]) ++step_;
    return {config_.inputs.data() + step_ * config_.n_inputs, config_.n_inputs};
  }

  [[nodiscard]] const InputScheduleConfig& config() const noexcept { return config_; }

 private:
  InputScheduleConfig config_;
  size_t step_ = 0;
};

}  // namespace rotorlab::laws
