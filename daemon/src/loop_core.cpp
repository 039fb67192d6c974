#include "rotorlab/daemon/loop_core.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "rotorlab/host/plugin_host.hpp"
#include "rotorlab/plants/deployment_plant.hpp"

namespace rotorlab::daemon {
namespace {

// The envelope first (rig.output_min/max from the plant's stops where the deployment sets none):
// the rig's shape and the supervisor's limits read it.
host::RigShape ShapeWithEnvelope(config::Deployment& d, const plants::Plant& plant) {
  plants::ResolveEnvelope(d, plant);
  return host::RigShapeOf(d, plant);
}

}  // namespace

SafetyLimits SafetyLimitsOf(const config::Deployment& d, uint32_t n_y) {
  SafetyLimits limits;
  limits.n_y = n_y;
  for (uint32_t i = 0; i < n_y; ++i) {
    if (i < d.rig.output_min.size()) limits.y_min[i] = d.rig.output_min[i];
    if (i < d.rig.output_max.size()) limits.y_max[i] = d.rig.output_max[i];
    if (i < d.rig.output_rate_max.size()) limits.rate_max[i] = d.rig.output_rate_max[i];
  }
  limits.rate_window_ns = static_cast<int64_t>(d.rig.rate_window_ms * 1e6);
  limits.stale_gap_ns = static_cast<int64_t>(d.executive.sensor_timeout_ms * 1e6);
  limits.stale_fault_ns = static_cast<int64_t>(d.safety.stale_fault_ms * 1e6);
  limits.budget_strikes = static_cast<uint32_t>(d.safety.budget_strikes);
  return limits;
}

SwapLimits SwapLimitsOf(const config::Deployment& d) {
  SwapLimits limits;
  limits.budget_ns = static_cast<int64_t>(d.executive.controller_budget_us * 1e3);
  limits.window_cycles = static_cast<uint64_t>(std::llround(d.executive.rollback_window_ms * 1e-3 * d.executive.rate_hz));
  limits.hang_ms = d.safety.hang_ms;
  return limits;
}

LoopSettings LoopSettingsOf(const config::Deployment& d) {
  LoopSettings settings;
  settings.timing = d.executive.timing;
  settings.rate_hz = d.executive.rate_hz;
  settings.sensor_timeout_ns = static_cast<int64_t>(d.executive.sensor_timeout_ms * 1e6);
  settings.lossless_telemetry = d.telemetry.lossless;
  return settings;
}

LoopCore::LoopCore(config::Deployment deployment, const std::string& plugin_dir)
    : deployment_(std::move(deployment)),
      plant_(plants::MakeDeploymentPlant(deployment_)),
      rig_(ShapeWithEnvelope(deployment_, *plant_)),
      supervisor_(SafetyLimitsOf(deployment_, rig_.n_y)),
      ring_(std::make_unique<TelemetryRing>()),
      store_(deployment_, rig_, host::PluginSearchPath(deployment_, plugin_dir)) {
  plant_->SafeInput(std::span<double>(safe_u_, rig_.n_u));
  std::copy(deployment_.rig.reference.begin(), deployment_.rig.reference.end(), reference_);
  const config::ControllerConfig* active = deployment_.FindController(deployment_.rig.controller);
  initial_ = store_.Create(*active);
  const uint32_t initial_slot = names_.Assign(active->name);
  requests_ = std::make_unique<RequestPort>(mailbox_, events_, PrepareSchedule(deployment_, store_, names_));
  excitation_ = std::make_unique<ExcitationSchedule>(deployment_.excitation, plant_->input_names(), deployment_.executive.rate_hz);
  engine_ = std::make_unique<SwapEngine>(rig_, SwapLimitsOf(deployment_), supervisor_, *requests_, events_, names_, stats_, timing_, safe_u_, initial_,
                                         initial_slot);
}

std::unique_ptr<ControlLoop> LoopCore::MakeLoop(const LoopSettings& settings, SensorSource& sensor, CommandSink& commands) {
  return std::make_unique<ControlLoop>(rig_, settings, sensor, commands, supervisor_, *engine_, *requests_, *excitation_, events_,
                                       LoopOutputs{*ring_, stats_, timing_}, safe_u_, reference_);
}

}  // namespace rotorlab::daemon
