#include "simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "rotorlab/control/integrators.hpp"
#include "rotorlab/plants/deployment_plant.hpp"

namespace rotorlab::sim {
namespace {

int IndexOf(std::span<const std::string_view> names, const std::string& name) {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

size_t Samples(double ms, double rate_hz) { return static_cast<size_t>(std::llround(ms * 1e-3 * rate_hz)); }

double End(double start_s, double duration_s) { return duration_s > 0.0 ? start_s + duration_s : std::numeric_limits<double>::infinity(); }

}  // namespace

Simulator::Simulator(const config::Deployment& d, uint64_t seed_override)
    : rng_(seed_override != 0 ? seed_override : d.sim.seed),
      period_s_(1.0 / d.sim.rate_hz),
      steps_per_period_(std::max(1, static_cast<int>(std::ceil(period_s_ / d.sim.step_s - 1e-9)))) {
  plant_ = plants::MakeSimulatedPlant(d);  // the deployment's plant with [sim.truth] applied
  std::vector<double> safe(plant_->num_inputs()), lo(plant_->num_inputs()), hi(plant_->num_inputs());
  plant_->SafeInput(safe);
  for (size_t i = 0; i < safe.size(); ++i) {
    lo[i] = plant_->input_min(i);
    hi[i] = plant_->input_max(i);
  }
  hold_.emplace(safe, lo, hi, static_cast<int64_t>(d.sim.command_timeout_ms * 1e6));
  x_.size = plant_->num_states();
  plant_->RestState(x_.span());  // default start: at rest, safe output applied
  if (!d.sim.initial_state.empty()) std::copy(d.sim.initial_state.begin(), d.sim.initial_state.end(), x_.data.begin());
  for (const plants::MechanicalStop& stop : plant_->stops()) {
    const double v = x_[stop.position_state];
    if (v < stop.min || v > stop.max) {
      char why[160];
      std::snprintf(why, sizeof why, "%s = %g is beyond the rig's mechanical stops [%g, %g]", std::string(plant_->state_names()[stop.position_state]).c_str(), v,
                    stop.min, stop.max);
      throw config::ConfigError(d.path, d.sim.initial_state_line > 0 ? d.sim.initial_state_line : d.sim.line, "sim.initial_state", why);
    }
  }
  commanded_.size = applied_.size = plant_->num_inputs();
  disturbance_.size = plant_->num_disturbances();
  actuator_line_.resize(Samples(d.sim.actuator_delay_ms, d.sim.rate_hz) + 1);
  for (auto& slot : actuator_line_) slot.size = plant_->num_inputs();
  ApplySafeOutput();

  const auto outputs = plant_->output_names();
  channels_.resize(outputs.size());
  size_t max_delay = 0;
  for (const auto& c : d.sim.sensors) {
    Channel& ch = channels_[static_cast<size_t>(IndexOf(outputs, c.name))];
    ch.noise_std = c.noise_std;
    ch.quantum = c.quantum;
    ch.hold_periods = c.rate_hz > 0.0 ? std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(d.sim.rate_hz / c.rate_hz))) : 1;
    ch.delay_samples = Samples(c.delay_ms, d.sim.rate_hz);
    max_delay = std::max(max_delay, ch.delay_samples);
  }
  for (const auto& dist : d.sim.disturbances) {
    disturbances_.push_back({IndexOf(plant_->disturbance_names(), dist.input), dist.start_s, End(dist.start_s, dist.duration_s), dist.value});
  }
  for (const auto& f : d.sim.faults) {
    Fault fault{};
    const std::string& k = f.kind;
    fault.kind = k == "stuck"          ? FaultKind::kStuck
                 : k == "nan"          ? FaultKind::kNan
                 : k == "out_of_range" ? FaultKind::kOutOfRange
                 : k == "delayed"      ? FaultKind::kDelayed
                 : k == "intermittent" ? FaultKind::kIntermittent
                                       : FaultKind::kOff;
    fault.channel = f.channel.empty() ? -1 : IndexOf(outputs, f.channel);
    fault.start_s = f.start_s;
    fault.end_s = End(f.start_s, f.duration_s);
    fault.value = f.value;
    fault.delay_samples = Samples(f.delay_ms, d.sim.rate_hz);
    fault.probability = f.probability;
    max_delay = std::max(max_delay, fault.delay_samples);
    faults_.push_back(fault);
  }
  history_.resize(max_delay + 1);
  for (auto& h : history_) h.size = outputs.size();
}

void Simulator::ApplyCommand(std::span<const double> u, int64_t now_ns) noexcept {
  hold_->Accept(u, now_ns);
  std::copy(hold_->output().begin(), hold_->output().end(), commanded_.data.begin());
  if (actuator_line_.size() == 1) applied_ = commanded_;  // no transport delay: the drive follows at once
}

void Simulator::ApplySafeOutput() noexcept {
  plant_->SafeInput(commanded_.span());
  applied_ = commanded_;
  for (auto& slot : actuator_line_) slot = commanded_;
}

bool Simulator::CheckCommandTimeout(int64_t now_ns) noexcept {
  if (!hold_->CheckTimeout(now_ns)) return false;
  ApplySafeOutput();  // at once, bypassing the actuator delay
  return true;
}

void Simulator::UpdateDisturbance(double t_s) noexcept {
  for (size_t i = 0; i < disturbance_.size; ++i) disturbance_[i] = 0.0;
  for (const auto& dist : disturbances_) {
    if (t_s >= dist.start_s && t_s < dist.end_s) disturbance_[static_cast<size_t>(dist.input)] += dist.value;
  }
}

void Simulator::Advance() noexcept {
  if (actuator_line_.size() > 1) {
    // The command written now comes out of the line `delay` periods later.
    actuator_line_[actuator_head_] = commanded_;
    actuator_head_ = (actuator_head_ + 1) % actuator_line_.size();
    applied_ = actuator_line_[actuator_head_];
  }
  const double h = period_s_ / steps_per_period_;
  const double t0 = time_s();
  auto f = [this](std::span<const double> x, std::span<const double> u, std::span<double> xdot) noexcept {
    plant_->Evaluate(x, u, disturbance_.span(), xdot, plants::kSimulation);
  };
  for (int i = 0; i < steps_per_period_; ++i) {
    UpdateDisturbance(t0 + i * h);  // piecewise constant over each RK4 step
    control::Rk4Step(f, x_.span(), applied_.span(), h);
    plant_->ApplyStops(x_.span());  // inelastic contact with the rig's mechanical stops
  }
  ++period_index_;
}

double Simulator::Delayed(size_t channel, size_t samples) const noexcept {
  const size_t available = std::min<uint64_t>(samples, sensed_ - 1);  // before the first samples: the oldest one
  return history_[(history_head_ + history_.size() - available) % history_.size()][channel];
}

Reading Simulator::Sense(std::span<double> y) noexcept {
  const size_t n = channels_.size();
  const double t = time_s();
  control::SignalBuffer truth;
  truth.size = n;
  plant_->Output(x_.span(), truth.span());
  // 1. The sensor: noise, quantisation, the channel's own rate (held in between).
  history_head_ = (history_head_ + 1) % history_.size();
  for (size_t i = 0; i < n; ++i) {
    Channel& ch = channels_[i];
    if (period_index_ % ch.hold_periods == 0 || sensed_ == 0) {
      double v = truth[i];
      if (ch.noise_std > 0.0) v += ch.noise_std * gauss_(rng_);
      if (ch.quantum > 0.0) v = std::round(v / ch.quantum) * ch.quantum;
      ch.held = v;
    }
    history_[history_head_][i] = ch.held;
  }
  ++sensed_;
  // 2. Transport delay per channel.
  for (size_t i = 0; i < n; ++i) y[i] = Delayed(i, channels_[i].delay_samples);
  // 3. Injected faults.
  Reading reading;
  for (Fault& f : faults_) {
    const bool active = t >= f.start_s && t < f.end_s;
    if (!active) {
      f.latched = false;
      continue;
    }
    const auto ch = static_cast<size_t>(f.channel);
    switch (f.kind) {
      case FaultKind::kStuck:
        if (!f.latched) {
          f.stuck_value = y[ch];
          f.latched = true;
        }
        y[ch] = f.stuck_value;
        break;
      case FaultKind::kNan: y[ch] = std::numeric_limits<double>::quiet_NaN(); break;
      case FaultKind::kOutOfRange: y[ch] = f.value; break;
      case FaultKind::kDelayed: y[ch] = Delayed(ch, f.delay_samples); break;
      case FaultKind::kIntermittent: reading.lost = reading.lost || uniform_(rng_) < f.probability; break;
      case FaultKind::kOff: break;
    }
  }
  if (reading.lost) ++lost_samples_;
  return reading;
}

}  // namespace rotorlab::sim
