#pragma once
// The in-process engine (`rotorlab experiment --engine inproc`, docs/experiments.md): one lockstep
// run of a deployment with the simulator (sim::Simulator, as rotorlab-sim runs it) and rotorlabd's
// cycle (daemon::ControlLoop with the same SwapEngine, SafetySupervisor, schedule, excitation and
// dlopen'ed controller plugins) in one thread of this process. No RouDi, no DDS, no cross-process
// wake-up: where the full stack passes a sample and a command through iceoryx, the loop's sensor
// source steps the simulator itself, in the order rotorlab-sim's lockstep does (publish sample k,
// take the command answering k, advance one period, publish k+1). The loop's telemetry records
// are what the daemon would have published as State, in cycle order, none lost: an experiment's
// data.csv from them is byte-identical to the full stack's (tests/integration/inproc_test.cpp).
//
// Not realtime-safe (a configuration-time object that runs a whole simulation); the loop inside
// it is the daemon's RT code, unchanged.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/telemetry.hpp"

namespace rotorlab::engine {

struct InprocOptions {
  std::string plugin_dir;    ///< overrides executive.plugin_dir (as rotorlabd --plugin-dir); empty: the deployment's search path
  std::string sim_log_path;  ///< the simulator's per-period CSV (rotorlab-sim --log), written after the run; empty: none
  double duration_s = 0.0;   ///< simulated time (rotorlab-sim --duration); > 0
};

struct InprocOutcome {
  uint64_t samples_published = 0;  ///< what rotorlab-sim's exit line calls "samples"
  uint64_t cycles = 0;             ///< the loop's cycles (one per published sample)
  std::vector<std::string> log;    ///< what rotorlabd would have logged of the run: faults, rollbacks, refused scheduled actions
  double run_s = 0.0;              ///< wall time of the loop alone [s] (not the set-up, not writing the simulator's log)
  /// The simulator's true state at each period, row k at simulated time k·period (the rows of its
  /// log): state_size values per row.
  std::vector<double> states;
  size_t state_size = 0;
};

/// One cycle's record and the name of the controller that produced its u (State's fields).
using RecordSink = std::function<void(const daemon::TelemetryRecord& record, const char* controller)>;

/// Runs `deployment` (lockstep: executive.timing and sim.mode "lockstep") for options.duration_s of
/// simulated time, calling `sink` for every cycle in order. @throws config::ConfigError and
/// std::runtime_error as rotorlabd and rotorlab-sim refuse at start-up (a plugin that does not
/// load, a deployment that is not lockstep).
InprocOutcome RunInproc(const config::Deployment& deployment, const InprocOptions& options, const RecordSink& sink);

/// A recorded run to replay (`rotorlab replay`): its rows' times [s] and, per channel, the measured
/// outputs and the references (empty: the deployment's reference throughout).
struct ReplayInput {
  std::vector<double> t_s;
  std::vector<std::vector<double>> y;  ///< [output][row]
  std::vector<std::vector<double>> r;  ///< [output][row], or empty
};

/// Feeds the recording's measurements and references through `controller` of `deployment`, open
/// loop, a cycle per row on the same loop (supervisor, limits, the plugin's update) as RunInproc,
/// calling `sink` for every cycle: its u is what that controller would have commanded. The
/// deployment's schedule and excitation are not applied (the recorded references are). @throws as
/// RunInproc, and for a controller the deployment does not have.
InprocOutcome RunReplay(const config::Deployment& deployment, const std::string& controller, const ReplayInput& in, const RecordSink& sink);

}  // namespace rotorlab::engine
