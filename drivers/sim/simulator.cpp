#include "simulator.hpp"

#include <algorithm>
#include <cmath>

#include "rotorlab/control/integrators.hpp"
#include "rotorlab/plants/plant_factory.hpp"

namespace rotorlab::sim {

Simulator::Simulator(const config::Deployment& d)
    : step_s_(d.sim.step_s), timeout_ns_(static_cast<int64_t>(d.sim.command_timeout_ms * 1e6)) {
  plant_ = plants::MakePlant(d.rig.plant, {.trms = {d.trms.clamp_speeds, d.trms.printed_main_polynomial, d.trms.input_limit}});
  x_.size = plant_->num_states();
  plant_->RestState(x_.span());  // default start: at rest, safe output applied
  if (!d.sim.initial_state.empty()) std::copy(d.sim.initial_state.begin(), d.sim.initial_state.end(), x_.data.begin());
  u_.size = plant_->num_inputs();
  ApplySafeOutput();
}

void Simulator::ApplyCommand(std::span<const double> u, int64_t now_ns) noexcept {
  const size_t n = std::min(u.size(), u_.size);
  for (size_t i = 0; i < n; ++i) {
    // A non-finite command is not applied: the drive keeps the previous value.
    if (std::isfinite(u[i])) u_[i] = std::clamp(u[i], plant_->input_min(i), plant_->input_max(i));
  }
  last_command_ns_ = now_ns;
  in_timeout_ = false;
}

void Simulator::ApplySafeOutput() noexcept { plant_->SafeInput(u_.span()); }

bool Simulator::CheckCommandTimeout(int64_t now_ns) noexcept {
  if (in_timeout_ || last_command_ns_ < 0) return false;
  if (now_ns - last_command_ns_ <= timeout_ns_) return false;
  in_timeout_ = true;
  ApplySafeOutput();
  return true;
}

void Simulator::Advance(double dt_s) noexcept {
  const int steps = std::max(1, static_cast<int>(std::ceil(dt_s / step_s_ - 1e-9)));
  const double h = dt_s / steps;
  auto f = [this](std::span<const double> x, std::span<const double> u, std::span<double> xdot) noexcept { plant_->Derivative(x, u, xdot); };
  for (int i = 0; i < steps; ++i) control::Rk4Step(f, x_.span(), u_.span(), h);
  t_s_ += dt_s;
}

void Simulator::Sense(std::span<double> y) const noexcept { plant_->Output(x_.span(), y); }

}  // namespace rotorlab::sim
