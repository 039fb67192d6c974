#pragma once
// One TOML file per deployment (a rig, its plant, its controllers, the executive, the simulator,
// telemetry and DDS), read by rotorlab-sim, rotorlabd and the CLI. The schema is documented in
// docs/configuration.md. Not realtime-safe: configuration time only.

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace rotorlab::config {

/// A controller parameter as written in [controllers.NAME.params]; interpreted by the plugin.
struct Param {
  std::string key;
  std::variant<double, bool, std::string, std::vector<double>> value;
  int line = 0;
};

struct ControllerConfig {
  std::string name;    ///< the table name in [controllers.NAME]
  std::string plugin;  ///< plugin file stem: <plugin_dir>/librotorlab_<plugin>.so
  std::vector<Param> params;
  int line = 0;
};

struct RigConfig {
  std::string name;               ///< iceoryx instance and DDS key; [a-z0-9_-]
  std::string plant = "trms";
  std::vector<double> reference;  ///< initial setpoint, one per output [rad]
  std::string controller;         ///< active at start; one of [controllers.*]
};

struct ExecutiveConfig {
  double rate_hz = 1000.0;
  std::string timing = "timer";
  std::string plugin_dir;          ///< empty: <dir of rotorlabd>/../lib/rotorlab/plugins
  double sensor_timeout_ms = 50.0; ///< no fresh sample for this long → safe output
};

struct RtConfig {
  int priority = 80;          ///< SCHED_FIFO priority of the RT thread
  int cpu = -1;               ///< CPU of the RT thread; −1 = not pinned
  bool lock_memory = true;
  bool allow_non_rt = false;  ///< start even if SCHED_FIFO is refused
};

struct SimConfig {
  double rate_hz = 1000.0;               ///< sensor publication rate [Hz]
  double step_s = 0.001;                 ///< RK4 step [s]
  std::vector<double> initial_state;     ///< plant state at start; empty = the plant's rest
  double command_timeout_ms = 100.0;     ///< no command for this long → the rig's safe output
};

struct TrmsConfig {
  bool clamp_speeds = true;
  bool printed_main_polynomial = false;
  double input_limit = 1.0;
};

struct TelemetryConfig {
  int state_decimation = 10;       ///< publish State every N cycles
  double status_period_ms = 500.0;
};

struct DdsConfig {
  int domain = 0;
  bool loopback = true;  ///< interface lo, no multicast, peer 127.0.0.1
};

struct Deployment {
  std::string path;
  std::string hash;  ///< FNV-1a 64 of the file's bytes, hex
  RigConfig rig;
  ExecutiveConfig executive;
  RtConfig rt;
  SimConfig sim;
  TrmsConfig trms;
  TelemetryConfig telemetry;
  DdsConfig dds;
  std::vector<ControllerConfig> controllers;

  [[nodiscard]] const ControllerConfig* FindController(const std::string& name) const noexcept;
};

/// Read and validate a deployment file. @throws ConfigError naming file, line, key and expectation.
Deployment LoadDeployment(const std::string& path);
/// The same from text; `source_name` is used in messages. @throws ConfigError.
Deployment ParseDeployment(const std::string& text, const std::string& source_name);

}  // namespace rotorlab::config
