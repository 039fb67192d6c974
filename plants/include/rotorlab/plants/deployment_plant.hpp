#pragma once
// The plant of a deployment, as every program builds it: the model of rig.plant with the plant
// table's options and parameters, a refused setting reported as the deployment's ConfigError (file,
// line, "trms.nominal.k_v"), and the deployment's plant-dependent lengths and names checked.
// A header-only bridge for the programs (they link both plants and config); nothing in plants/
// itself includes it. Not realtime-safe.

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
  config::CheckAgainstPlant(d, plant->num_states(), plant->output_names(), plant->disturbance_names());
  return plant;
}

}  // namespace rotorlab::plants
