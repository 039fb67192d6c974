#pragma once
// The `rotorlab` verbs. Each returns the process exit code: 0 ok, 1 bad usage, 2 no answer from the
// rig (or a configuration refused), 3 no trim.

#include <optional>
#include <string>
#include <vector>

#include "dds_client.hpp"

namespace rotorlab::tools {

struct MonitorOptions {
  int count = 0;         ///< stop after N State samples (0: until Ctrl-C)
  bool json = false;     ///< JSON lines instead of the live view
  double seconds = 0.0;  ///< stop after this long (0: no limit)
};

/// `rotorlab plant …`: which plant, built from which settings.
struct PlantOptions {
  std::string plant;
  std::string config_path;        ///< take the plant table from this deployment
  std::vector<std::string> sets;  ///< key=value options; nominal.NAME=… and scale.NAME=… for parameters
  bool json = false;
};

int RunPlantInfo(const PlantOptions& options);
int RunPlantLinearize(const PlantOptions& options, const std::vector<double>& x, const std::vector<double>& u);
/// Exit 3 when the plant has no equilibrium there.
int RunPlantTrim(const PlantOptions& options, std::optional<double> elevation_rad, std::optional<double> altitude_m);

int RunMonitor(const ConnectOptions& connect, const MonitorOptions& options);
int RunStatus(const ConnectOptions& connect, bool json);

}  // namespace rotorlab::tools
