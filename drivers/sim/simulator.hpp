#pragma once
// The simulated rig, independent of any IPC: a plant integrated by fixed-step RK4 with the last
// command held (zero-order hold), and the driver-side command timeout after which the rig's safe
// output is applied (design.md §1, §6). Realtime-safe: Advance, ApplyCommand, Sense.

#include <array>
#include <memory>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/control/fixed_vector.hpp"
#include "rotorlab/plants/plant.hpp"

namespace rotorlab::sim {

class Simulator {
 public:
  /// Not realtime-safe. @throws std::invalid_argument for an unknown plant.
  explicit Simulator(const config::Deployment& deployment);

  /// A new command arrived at now_ns: saturate and hold it. Realtime-safe.
  void ApplyCommand(std::span<const double> u, int64_t now_ns) noexcept;
  /// Apply the safe output now (shutdown, timeout). Realtime-safe.
  void ApplySafeOutput() noexcept;
  /// Check the command timeout at now_ns; returns true if it fired on this call. Realtime-safe.
  bool CheckCommandTimeout(int64_t now_ns) noexcept;
  /// Integrate dt_s [s] with the held input in RK4 steps no longer than the configured step.
  void Advance(double dt_s) noexcept;
  /// Sensor outputs now. Realtime-safe.
  void Sense(std::span<double> y) const noexcept;

  [[nodiscard]] const plants::Plant& plant() const noexcept { return *plant_; }
  [[nodiscard]] std::span<const double> state() const noexcept { return x_.span(); }
  [[nodiscard]] std::span<const double> applied_input() const noexcept { return u_.span(); }
  [[nodiscard]] bool in_timeout() const noexcept { return in_timeout_; }
  [[nodiscard]] double time_s() const noexcept { return t_s_; }

 private:
  std::unique_ptr<plants::Plant> plant_;
  control::StateBuffer x_;
  control::SignalBuffer u_;
  double step_s_;
  int64_t timeout_ns_;
  int64_t last_command_ns_ = -1;
  bool in_timeout_ = false;
  double t_s_ = 0.0;
};

}  // namespace rotorlab::sim
