#pragma once
// An experiment scenario (`rotorlab experiment SCENARIO.toml`, docs/experiments.md): a deployment
// file plus what to do with it — reference and swap schedules, disturbances, sensor noise, plant
// parameter scaling, controller parameter overrides — and the derived deployment that runs it in
// lockstep. Unknown keys are errors. Not realtime-safe: configuration time only.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rotorlab/config/error.hpp"
#include "rotorlab/config/deployment.hpp"

namespace rotorlab::config {

struct ScenarioReference {
  double t_s = 0.0;
  std::vector<double> value;  ///< one per output [output units]
  double ramp_s = 0.0;        ///< 0 = a step
  int line = 0;
};

struct ScenarioDisturbance {
  double t_s = 0.0;
  double duration_s = 0.0;  ///< 0 = a step that stays
  std::string channel;      ///< a disturbance input of the plant
  double value = 0.0;
  int line = 0;
};

struct ScenarioSwap {
  double t_s = 0.0;
  std::string controller;
  int line = 0;
};

struct Scenario {
  std::string path;
  std::string title;           ///< for plots and reports; default: the file's stem
  std::string config_path;     ///< the deployment, resolved against the scenario's directory
  std::string controller;      ///< active at t = 0; empty = the deployment's rig.controller
  double duration_s = 0.0;
  uint64_t seed = 1;
  std::vector<double> initial_state;  ///< overrides sim.initial_state (empty: the deployment's)
  std::vector<ScenarioReference> references;  ///< sorted by t_s
  std::vector<double> noise_sigma;            ///< per output; empty = the deployment's sensors
  std::vector<double> noise_quantum;          ///< per output, with noise_sigma: the sensor's resolution (0: none) [output units]
  int noise_line = 0;
  std::vector<ScenarioDisturbance> disturbances;
  std::vector<ScenarioSwap> swaps;
  std::vector<ExcitationConfig> excitation;  ///< [[excitation]], as in a deployment (t from the run's start)
  std::string text;  ///< the file's bytes (the derived deployment re-reads the tables from it)
};

/// Read and check a scenario. @throws ConfigError (file, line, key, expectation).
Scenario LoadScenario(const std::string& path);
Scenario ParseScenario(const std::string& text, const std::string& source_name);

/// The deployment that runs `scenario` in lockstep as rig `rig_name`, as TOML text: the scenario's
/// deployment with executive.timing and sim.mode = "lockstep", sim.rate_hz = executive.rate_hz,
/// sim.seed, sim.initial_state, State on every cycle, rt.allow_non_rt, the references and swaps as [[schedule]],
/// the disturbances appended to [[sim.disturbances]], the excitation to [[excitation]], noise as
/// [sim.sensors.NAME].noise_std,
/// [plant.scale] multiplied into [<plant>.scale], [controller.params] over the controller's params.
/// `outputs` are the plant's output names. @throws ConfigError.
std::string ExperimentDeployment(const Scenario& scenario, std::span<const std::string_view> outputs, const std::string& rig_name);

}  // namespace rotorlab::config
