#pragma once
// The plant of a deployment, as every program builds it: the model of rig.plant with the plant
// table's options and parameters, a refused setting reported as the deployment's ConfigError (file,
// line, "trms.nominal.k_v"), and the deployment's plant-dependent lengths and names checked.
// A header-only bridge for the programs (they link both plants and config); nothing in plants/
// itself includes it. Not realtime-safe.

#include <limits>
#include <memory>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/plants/plant_factory.hpp"

namespace rotorlab::plants {

/// @throws config::ConfigError.
inline std::unique_ptr<Plant> MakeDeploymentPlant(const config::Deployment& d) {
  std::unique_ptr<Plant> plant;
  try {
    plant = MakePlant(d.rig.plant, d.plant);
  } catch (const SettingError& e) {
    throw config::PlantSettingError(d, e);
  }
  config::CheckAgainstPlant(d, plant->num_states(), plant->output_names(), plant->disturbance_names(), plant->input_names());
  return plant;
}

/// The plant rotorlab-sim simulates: the deployment's with [sim.truth] applied
/// (config::SimulatedPlantSettings); a refused truth setting names its sim.truth key.
/// @throws config::ConfigError.
inline std::unique_ptr<Plant> MakeSimulatedPlant(const config::Deployment& d) {
  if (d.sim.truth_nominal.empty() && d.sim.truth_scale.empty()) return MakeDeploymentPlant(d);
  config::Deployment truth = d;
  truth.plant = config::SimulatedPlantSettings(d);
  truth.plant.table = "sim.truth (on [" + d.plant.table + "])";
  return MakeDeploymentPlant(truth);
}

/// The margin the default envelope keeps inside each mechanical stop: this fraction of its span.
inline constexpr double kEnvelopeMarginOfSpan = 0.05;

/// Safe by default: a deployment that sets no envelope (rig.output_min and rig.output_max both
/// absent) gets the plant's mechanical stops less kEnvelopeMarginOfSpan of their span, in output
/// units; outputs without a stop stay unbounded. Likewise a deployment without rig.output_rate_max
/// gets the stops' speed bounds (MechanicalStop::max_speed) as its rate envelope.
inline void DefaultEnvelope(config::Deployment& d, const Plant& plant) {
  const auto ranges = StopRanges(plant);
  if (d.rig.output_min.empty() && d.rig.output_max.empty() && !ranges.empty()) {
    d.rig.output_min.assign(plant.num_outputs(), -std::numeric_limits<double>::infinity());
    d.rig.output_max.assign(plant.num_outputs(), std::numeric_limits<double>::infinity());
    for (const OutputRange& r : ranges) {
      const double margin = kEnvelopeMarginOfSpan * (r.max - r.min);
      d.rig.output_min[r.output] = r.min + margin;
      d.rig.output_max[r.output] = r.max - margin;
    }
    d.rig.envelope_from_stops = true;
  }
  if (d.rig.output_rate_max.empty() && !ranges.empty()) {
    d.rig.output_rate_max.assign(plant.num_outputs(), std::numeric_limits<double>::infinity());
    for (const OutputRange& r : ranges) d.rig.output_rate_max[r.output] = r.max_speed;
    d.rig.rate_from_model = true;
  }
}

/// DefaultEnvelope, then the initial and every scheduled reference must lie inside the envelope.
/// @throws config::ConfigError.
inline void ResolveEnvelope(config::Deployment& d, const Plant& plant) {
  DefaultEnvelope(d, plant);
  config::CheckReferencesInEnvelope(d);
}

}  // namespace rotorlab::plants
