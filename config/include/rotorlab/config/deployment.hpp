#pragma once
// One TOML file per deployment (a rig, its plant, its controllers, the executive, the simulator,
// telemetry and DDS), read by rotorlab-sim, rotorlabd and the CLI. The schema is documented in
// docs/configuration.md. Not realtime-safe: configuration time only.

#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <string_view>
#include <string>
#include <variant>
#include <vector>

#include "rotorlab/common/setting.hpp"
#include "rotorlab/control/excitation.hpp"
#include "rotorlab/config/error.hpp"

namespace rotorlab::config {

/// A controller parameter as written in [controllers.NAME.params]; interpreted by the plugin.
using Param = Setting;

struct ControllerConfig {
  std::string name;    ///< the table name in [controllers.NAME]
  std::string plugin;  ///< plugin file stem: <plugin_dir>/librotorlab_<plugin>.so
  std::vector<Param> params;
  int line = 0;
};

struct RigConfig {
  std::string name;               ///< iceoryx instance and DDS key; [a-z0-9_-]
  std::string plant = "trms";     ///< trms | ce150 | quadrotor; its options are in the table of that name
  std::vector<double> reference;  ///< initial setpoint, one per output (empty: zeros) [output units]
  std::string controller;         ///< active at start; one of [controllers.*]
  std::vector<double> output_min, output_max;  ///< the outputs' envelope (empty: none) [output units]
  std::vector<double> output_rate_max;         ///< the outputs' rate envelope, |dy/dt| (empty: none) [output units/s]
  double rate_window_ms = 20.0;                ///< the span a rate is judged over [ms]
  int line = 0, reference_line = 0;
  /// Set when output_min/max were not in the file and were derived from the plant's mechanical
  /// stops (plants::ResolveEnvelope); an output without a stop is then unbounded (±infinity).
  bool envelope_from_stops = false;
  /// Set when output_rate_max was not in the file and was taken from the plant's speed bounds;
  /// an output without one is then unbounded (+infinity).
  bool rate_from_model = false;
};

/// The safety supervisor (docs/reliability.md): what latches a fault, besides the envelope.
struct SafetyConfig {
  double stale_fault_ms = 250.0;  ///< no fresh sample for this long latches sensor_stale (≥ executive.sensor_timeout_ms)
  int budget_strikes = 3;         ///< consecutive cycles over the controller budget that latch time_budget
  double hang_ms = 100.0;         ///< a controller call longer than this is interrupted: controller_hang
  int line = 0;
};

/// What the daemon accepts as a command (docs/reliability.md).
struct CommandsConfig {
  double max_age_s = 10.0;  ///< a command stamped longer ago than this (or this far ahead) is refused, and replays within it
  bool dds = true;          ///< take commands over DDS; false: telemetry only (the fallback without certificates)
  std::string local_socket; ///< a Unix socket for commands (empty: none)
};

/// How the executive's cycles are clocked (docs/architecture.md): its own absolute deadlines
/// (timer), one cycle per arriving sample or per sensor timeout (sensor), or one cycle per
/// sample and nothing else, on the simulator's time (lockstep: a run is reproducible).
enum class Timing : uint8_t { kTimer, kSensor, kLockstep };
/// "timer", "sensor", "lockstep": the config's words.
const char* TimingName(Timing t) noexcept;

/// How the simulator advances: on its own clock, or one period per command (lockstep).
enum class SimMode : uint8_t { kRealtime, kLockstep };
const char* SimModeName(SimMode m) noexcept;

struct ExecutiveConfig {
  double rate_hz = 1000.0;
  Timing timing = Timing::kTimer;  ///< executive.timing: "timer" | "sensor" | "lockstep"
  std::string plugin_dir;          ///< empty: <dir of rotorlabd>/../lib/rotorlab/plugins
  double sensor_timeout_ms = 50.0; ///< no fresh sample for this long → safe output
  double controller_budget_us = 0.0;  ///< max update() time before a rollback; 0 = one period
  double rollback_window_ms = 2000.0; ///< how long a swapped-out controller stays warm
};

/// Where lab users' own plugins live (docs/sdk.md): searched after executive.plugin_dir, in order,
/// for a `plugin = "NAME"` the shipped directory does not have.
inline constexpr const char* kUserPluginDir = "/var/lib/rotorlab/plugins";
struct PluginsConfig {
  std::vector<std::string> dirs{kUserPluginDir};
  int line = 0;
};

/// A commanded swap's preflight (docs/sdk.md): the candidate's check (rotorlab-preflight) from
/// the rig's current state, in a process of its own, before it is loaded into the daemon. Scheduled
/// swaps ([[schedule]]) are not preflighted: they are configured at start.
struct SwapConfig {
  bool preflight = true;     ///< swap.preflight
  double preflight_s = 5.0;  ///< swap.preflight_s: simulated closed-loop time [s]
  int line = 0;
};

struct RtConfig {
  int priority = 80;          ///< SCHED_FIFO priority of the RT thread
  int cpu = -1;               ///< CPU of the RT thread; −1 = not pinned
  bool lock_memory = true;
  size_t prefault_heap_kib = 4096;  ///< heap faulted in and kept by the allocator at start [KiB]
  bool allow_non_rt = false;  ///< start even if SCHED_FIFO, the CPU or memory locking is refused
};

/// One measured channel of the simulator ([sim.sensors.NAME], NAME an output of the plant).
struct SensorChannelConfig {
  std::string name;
  double noise_std = 0.0;  ///< white Gaussian noise σ [output unit]
  double quantum = 0.0;    ///< encoder resolution [output unit]; 0 = none
  double rate_hz = 0.0;    ///< update rate, held between updates (the quadrotor's 15 Hz sonar); 0 = every sample
  double delay_ms = 0.0;   ///< transport delay of this channel [ms]
  int line = 0;
};

/// A scheduled disturbance ([[sim.disturbances]]): an external torque pulse or step.
struct DisturbanceConfig {
  std::string input;       ///< one of the plant's disturbance inputs, e.g. "el_torque_nm"
  double start_s = 0.0;    ///< simulated time [s]
  double duration_s = 0.0; ///< 0 = a step that stays
  double value = 0.0;      ///< [unit of the input]
  int line = 0;
};

/// An injected sensor fault ([[sim.faults]]), for the reliability tests.
struct SensorFaultConfig {
  std::string kind;         ///< off | stuck | nan | out_of_range | delayed | intermittent
  std::string channel;      ///< an output of the plant; not used by intermittent (whole samples are lost)
  double start_s = 0.0;
  double duration_s = 0.0;  ///< 0 = until the end
  double value = 0.0;       ///< out_of_range: the value read
  double delay_ms = 0.0;    ///< delayed: how old the channel's value is
  double probability = 0.5; ///< intermittent: chance that a sample is lost
  int line = 0;
};

struct SimConfig {
  SimMode mode = SimMode::kRealtime;     ///< sim.mode: "realtime" (own clock) | "lockstep" (one period per command)
  double rate_hz = 1000.0;               ///< sensor publication rate [Hz]
  double step_s = 0.001;                 ///< RK4 step [s]
  std::vector<double> initial_state;     ///< plant state at start; empty = the plant's rest
  int initial_state_line = 0;
  double command_timeout_ms = 100.0;     ///< no command for this long → the rig's safe output
  uint64_t seed = 1;                     ///< seeds noise and intermittent faults: same seed, same run
  double actuator_delay_ms = 0.0;        ///< transport delay of commands [ms]
  std::vector<SensorChannelConfig> sensors;
  std::vector<DisturbanceConfig> disturbances;
  std::vector<SensorFaultConfig> faults;
  /// [sim.truth.nominal] and [sim.truth.scale]: the plant rotorlab-sim simulates differs from the
  /// deployment's plant table (the model the daemon and the controllers are given) by these:
  /// values replaced, factors multiplied. What `rotorlab experiment` puts a scenario's [plant.*] in.
  std::vector<Setting> truth_nominal, truth_scale;
  int line = 0;
};

struct TelemetryConfig {
  bool publish_state = true;       ///< false: no State on DDS (Status only), e.g. for latency benchmarks
  int state_decimation = 10;       ///< publish State every N cycles
  double status_period_ms = 500.0;
  /// Every State sample to every reader: a reliable keep-all writer and, in lockstep, an RT loop
  /// that waits for telemetry ring space instead of dropping. Set by `rotorlab experiment`; on a
  /// real rig a slow reader would then stall the telemetry (never the RT loop outside lockstep).
  bool lossless = false;
};

/// One channel of a DAQ card through Comedi ([[comedi.inputs]] / [[comedi.outputs]], docs/hardware.md).
struct ComediChannelConfig {
  std::string name;         ///< inputs: an output of the plant (az, el, …); outputs: an input of the plant (main, tail)
  std::string kind = "analog";  ///< inputs: analog (volts) | encoder (counts); outputs: analog
  int subdevice = 0, channel = 0;
  int range = 0;            ///< the Comedi range index (`comedi_test -t info` lists them)
  std::string aref = "ground";  ///< ground | common | diff | other
  double scale = 1.0;       ///< inputs: value = scale·raw + offset; outputs: volts = scale·u + offset
  double offset = 0.0;
  double volts_min = -10.0, volts_max = 10.0;  ///< outputs: the card's output is clamped to these [V]
  int line = 0;
};

struct ComediConfig {
  bool present = false;
  std::string device = "/dev/comedi0";
  double rate_hz = 1000.0;             ///< sampling and output rate [Hz]
  double command_timeout_ms = 100.0;   ///< no command for this long → the rig's safe output
  std::vector<ComediChannelConfig> inputs, outputs;
  int line = 0;
};

struct LogConfig {
  std::string level = "info";     ///< trace | debug | info | warn | error (the command line's --log-level wins)
  std::string target = "stderr";  ///< stderr (journald captures it under systemd) | journald (structured, directly)
  std::string audit;              ///< a JSON-lines file: every command, who sent it, what became of it (empty: none)
};

struct DdsConfig {
  int domain = 0;
  bool loopback = true;  ///< interface lo, no multicast, peer 127.0.0.1
  /// DDS Security (docs/security.md): an identity directory made by scripts/lab-ca.sh (cert.pem,
  /// key.pem, permissions.p7s; the CAs and governance in its parent). Empty: no security.
  std::string identity;
};

/// A timed action of the executive ([[schedule]]): a reference step (or ramp) or a controller swap
/// at the cycle whose time is t_s. In lockstep that is simulated time exactly, which is what
/// `rotorlab experiment` relies on; in timer and sensor mode it is the cycle count since start.
struct ScheduledAction {
  enum class Kind { kReference, kSwap };
  Kind kind = Kind::kReference;
  double t_s = 0.0;               ///< [s] from the first cycle
  std::vector<double> reference;  ///< kReference: one value per output [output units]
  double ramp_s = 0.0;            ///< kReference: linear ramp from the current reference [s]; 0 = step
  std::string controller;         ///< kSwap: a [controllers.NAME]
  int line = 0;
};

/// An [[excitation]] entry (docs/identification.md): a signal on one input of the plant from t_s
/// for its duration, added to the controller's output, or with open_loop the whole input: `trim`
/// plus the signal (no trim given: the controller's output at t_s, held). The envelope and every
/// other check stay active.
struct ExcitationConfig {
  std::string channel;            ///< an input of the plant
  control::ExcitationSpec signal;
  double t_s = 0.0;               ///< [s] from the first cycle
  bool open_loop = false;
  std::optional<double> trim;     ///< open_loop: the input around which to excite [input units]
  int line = 0;
};

struct Deployment {
  std::string path;
  std::string hash;  ///< FNV-1a 64 of the file's bytes, hex
  RigConfig rig;
  PluginsConfig plugins;
  SwapConfig swap;
  ExecutiveConfig executive;
  RtConfig rt;
  SimConfig sim;
  PlantSettings plant;  ///< the [<rig.plant>] table: options, [.nominal] and [.scale]
  TelemetryConfig telemetry;
  DdsConfig dds;
  SafetyConfig safety;
  CommandsConfig commands;
  LogConfig log;
  ComediConfig comedi;  ///< [comedi]: the hardware driver rotorlab-comedi (absent: the rig is simulated)
  std::vector<ControllerConfig> controllers;
  std::vector<ScheduledAction> schedule;  ///< sorted by t_s (stable)
  std::vector<ExcitationConfig> excitation;  ///< in file order; no two overlap on one channel

  [[nodiscard]] const ControllerConfig* FindController(const std::string& name) const noexcept;
};

/// [[excitation]] tables from TOML text (the excite command's, `rotorlab excite FILE`), checked
/// as a deployment's are at `rate_hz` (channels are the plant's to check). @throws ConfigError
/// naming `source` and the line.
std::vector<ExcitationConfig> ParseExcitation(const std::string& text, const std::string& source, double rate_hz);
/// The entries as TOML text ParseExcitation reads back (compact: what `rotorlab excite` sends).
std::string ExcitationText(const std::vector<ExcitationConfig>& entries);

/// The plant table rotorlab-sim builds its plant from: the deployment's, with [sim.truth.nominal]
/// replacing values and [sim.truth.scale] multiplying factors. Not realtime-safe.
PlantSettings SimulatedPlantSettings(const Deployment& d);

/// Checks what only the plant knows: reference and initial_state lengths, sensor channel,
/// disturbance and excitation channel names. @throws ConfigError.
void CheckAgainstPlant(const Deployment& d, size_t num_states, std::span<const std::string_view> outputs,
                       std::span<const std::string_view> disturbances, std::span<const std::string_view> inputs);
/// Output i's envelope [lo, hi]; ±infinity where the rig has none.
std::pair<double, double> EnvelopeOf(const RigConfig& rig, size_t i);
/// Why `reference` (one value per output) is not inside the rig's envelope, e.g. "reference 1 = 9
/// is outside the rig's envelope [-0.9, 0.9]"; nullopt when it is (or there is none).
std::optional<std::string> OutsideEnvelope(const RigConfig& rig, std::span<const double> reference);
/// "az[rad] [-2.25, 2.25], el[rad] [-0.9, 0.9] (mechanical stops less a margin)": the envelope of
/// each output, labelled ("unbounded" for one without); "none" if there is none.
std::string EnvelopeText(const RigConfig& rig, std::span<const std::string> output_labels);
/// The initial reference and every scheduled one inside the envelope. @throws ConfigError.
void CheckReferencesInEnvelope(const Deployment& d);

/// A plant's SettingError as a ConfigError naming the file and the full key ("trms.nominal.k_v").
ConfigError PlantSettingError(const Deployment& d, const SettingError& e);

/// Read and validate a deployment file. @throws ConfigError naming file, line, key and expectation.
Deployment LoadDeployment(const std::string& path);
/// The same from text; `source_name` is used in messages. @throws ConfigError.
Deployment ParseDeployment(const std::string& text, const std::string& source_name);

}  // namespace rotorlab::config
