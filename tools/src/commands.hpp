#pragma once
// The `rotorlab` verbs. Each returns the process exit code: 0 ok, 1 bad usage, 2 no answer from the
// rig (or a configuration refused), 3 no trim, 4 a command refused by the daemon.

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

/// One Command to a rig and its reply (`rotorlab timing reset`, later swap/set/stop).
struct CommandOptions {
  std::string verb;
  std::string target;
  std::vector<double> values;
  double ramp_s = 0.0;
  std::string text;
  bool json = false;
};
/// Exit 0 applied, 2 no answer, 4 refused by the daemon (its code and reason printed).
int RunCommand(const ConnectOptions& connect, const CommandOptions& command);

/// `rotorlab design`: exit 0, 1 unknown controller, 3 no such report.
int RunDesign(const std::string& config_path, const std::string& controller, const std::string& what, bool json);

int RunMonitor(const ConnectOptions& connect, const MonitorOptions& options);
int RunStatus(const ConnectOptions& connect, bool json);

}  // namespace rotorlab::tools
