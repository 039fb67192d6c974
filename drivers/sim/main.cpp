// rotorlab-sim: the simulated rig as a driver process. Publishes SensorSample over iceoryx and
// applies ActuatorCommand with a zero-order hold (docs/architecture.md §1), in one of two modes:
//   realtime  its own clock: a sample every period on absolute deadlines (the driver shell every
//             driver shares, drivers/common); the rig's safe output when commands stop for
//             sim.command_timeout_ms;
//   lockstep  one period per actuator command, as fast as the loop allows: it publishes sample k,
//             waits for the command answering k, advances one period and publishes k+1. Time
//             does not pass without a command, so the run is bit-reproducible for a given seed.
// See docs/simulator.md.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>

#include "rotorlab/common/json.hpp"
#include "rotorlab/common/logging.hpp"
#include "rotorlab/common/signals.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/config/error.hpp"
#include "driver_shell.hpp"
#include "rotorlab/rt/rt_setup.hpp"
#include "sim_log_queue.hpp"
#include "simulator.hpp"

namespace {

using rotorlab::ipc::ActuatorCommand;
using rotorlab::ipc::SensorSample;

// The last line the simulator prints: what it applied last, for tests and operators.
void PrintExitSummary(const std::string& rig, const std::string& mode, const rotorlab::sim::Simulator& sim, const rotorlab::drivers::DriverShell& shell,
                      const rotorlab::sim::QueuedSimLog& log) {
  rotorlab::json::Writer w;
  w.BeginObject().Key("event").String("exit").Key("rig").String(rig).Key("mode").String(mode).Key("t").Number(sim.time_s());
  shell.WriteCounters(w);
  w.Key("lost_samples").Unsigned(sim.lost_samples()).Key("log_rows_dropped").Unsigned(log.dropped());
  w.Key("applied_u").Numbers(sim.applied_input()).Key("command_timeout").Bool(sim.in_timeout());
  w.Key("state").Numbers(sim.state()).EndObject();
  std::printf("%s\n", w.str().c_str());
  std::fflush(stdout);
}

// The simulated rig's part of a period: the command into the simulator's hold, one period of the
// plant integrated, the sensors read (and logged).
class SimRig final : public rotorlab::drivers::RigEnd {
 public:
  SimRig(const rotorlab::config::Deployment& d, rotorlab::sim::Simulator& sim, rotorlab::sim::QueuedSimLog& log) : d_(d), sim_(sim), log_(log) {}

  bool First(int64_t now_ns, SensorSample& sample) noexcept override { return Sense(now_ns, sample); }
  bool Period(int64_t now_ns, const ActuatorCommand* command, SensorSample& sample, bool* timed_out) noexcept override {
    if (command != nullptr) Accept(*command, now_ns);
    if (sim_.CheckCommandTimeout(now_ns)) {
      *timed_out = true;
      spdlog::warn("no actuator command for {} ms: safe output applied", d_.sim.command_timeout_ms);
    }
    sim_.Advance();
    return Sense(rotorlab::MonotonicNowNs(), sample);
  }

  void Accept(const ActuatorCommand& command, int64_t now_ns) noexcept {
    if (!any_command_) spdlog::info("first actuator command received");
    any_command_ = true;
    sim_.ApplyCommand(std::span<const double>(command.u, command.n), now_ns);
    if ((command.flags & rotorlab::ipc::kCommandFinal) != 0) spdlog::info("daemon stopped; holding its final (safe) command");
  }

  // The measured outputs now, stamped `stamp_ns`; false if a fault swallowed the sample. Logged either way.
  bool Sense(int64_t stamp_ns, SensorSample& sample) noexcept {
    sample.t_sample_ns = stamp_ns;
    const auto reading = sim_.Sense(std::span<double>(sample.y, sample.n));
    log_.Row(sim_, sample.seq, reading.lost, std::span<const double>(sample.y, sample.n));
    return !reading.lost;
  }

 private:
  const rotorlab::config::Deployment& d_;
  rotorlab::sim::Simulator& sim_;
  rotorlab::sim::QueuedSimLog& log_;
  bool any_command_ = false;
};

bool Done(const rotorlab::sim::Simulator& sim, double duration_s) { return rotorlab::TerminationRequested() || (duration_s > 0 && sim.time_s() >= duration_s - 1e-12); }

// Lockstep: publish sample k, wait for the command answering k, advance one period, publish k+1.
void RunLockstep(rotorlab::drivers::DriverShell& shell, SimRig& rig, rotorlab::sim::Simulator& sim, double duration_s) {
  shell.EnableWaiting();
  const auto period_ns = static_cast<int64_t>(std::llround(1e9 * sim.period_s()));
  auto publish_next = [&] {
    SensorSample sample = shell.NextSample();
    const bool sensed = rig.Sense(static_cast<int64_t>(sample.seq - 1) * period_ns, sample);  // simulated time of sample k
    shell.Publish(sample, !sensed);
    return sensed;
  };
  bool published = publish_next();
  int64_t waiting_since_ns = rotorlab::MonotonicNowNs();
  bool warned = false;
  while (!Done(sim, duration_s)) {
    if (published) {
      // Wait for the command that answers this very sample; anything older is ignored.
      if (!shell.WaitForCommand(100'000'000)) {
        if (!warned && rotorlab::MonotonicNowNs() - waiting_since_ns > 2'000'000'000) {
          spdlog::info("lockstep: waiting for rotorlabd to answer sample {} (time stands still meanwhile)", shell.seq());
          warned = true;
        }
        continue;
      }
      const ActuatorCommand* command = shell.TakeCommand(shell.seq());
      if (command == nullptr) continue;
      rig.Accept(*command, rotorlab::MonotonicNowNs());
    }
    // A lost sample gets no answer: the held command stays for one more period.
    sim.Advance();
    published = publish_next();
    waiting_since_ns = rotorlab::MonotonicNowNs();
    warned = false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorlab-sim - simulated rig (nonlinear plant + sensors) over iceoryx"};
  std::string config_path;
  std::string log_path;
  double duration_s = 0.0;
  uint64_t seed = 0;
  app.add_option("-c,--config", config_path, "deployment TOML file")->required();
  app.add_option("--duration", duration_s, "stop by itself after this many seconds of simulated time (0: until signalled)")->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "seed for noise and intermittent faults (overrides sim.seed; 0: the config's)");
  app.add_option("--log", log_path, "write every sample period to this CSV file (docs/simulator.md)");
  CLI11_PARSE(app, argc, argv);
  // Logs go to stderr (journald takes both); stdout carries only machine-readable output.
  rotorlab::logging::Configure("rotorlab-sim", {});
  rotorlab::InstallTerminationHandler();

  try {
    const auto deployment = rotorlab::config::LoadDeployment(config_path);
    rotorlab::logging::Configure("rotorlab-sim", {deployment.log.level, deployment.log.target});
    rotorlab::sim::Simulator sim(deployment, seed);
    // An empty path: no log. Created before the RT request below, so its writer thread is not RT.
    const bool lockstep = deployment.sim.mode == rotorlab::config::SimMode::kLockstep;
    rotorlab::sim::QueuedSimLog log(log_path, sim.plant(), lockstep ? rotorlab::sim::QueuedSimLog::WhenFull::kWait : rotorlab::sim::QueuedSimLog::WhenFull::kDrop);
    const std::string& rig = deployment.rig.name;

    rotorlab::ipc::InitIceoryxRuntime("rotorlab-sim", rig);
    rotorlab::drivers::DriverShell shell(rig, static_cast<uint32_t>(sim.plant().num_outputs()), static_cast<uint32_t>(sim.plant().num_inputs()));
    SimRig sim_rig(deployment, sim, log);

    // The simulator runs just below the daemon's RT priority, unpinned.
    rotorlab::rt::RtRequest request;
    request.priority = deployment.rt.priority > 1 ? deployment.rt.priority - 1 : 0;
    request.lock_memory = false;
    const auto report = rotorlab::rt::ApplyRtRequest(request);
    spdlog::info("rig '{}': {}; {} mode, {} Hz, RK4 step {} s; {}", rig, sim.plant().description(), rotorlab::config::SimModeName(deployment.sim.mode), deployment.sim.rate_hz,
                 deployment.sim.step_s, report.Summary());

    if (lockstep) RunLockstep(shell, sim_rig, sim, duration_s);
    else shell.RunRealtime(sim_rig, static_cast<int64_t>(std::llround(1e9 * sim.period_s())), duration_s);
    if (log.dropped() > 0) spdlog::warn("the log's writer fell behind: {} rows dropped (the seq column shows where)", log.dropped());
    PrintExitSummary(rig, rotorlab::config::SimModeName(deployment.sim.mode), sim, shell, log);
    return 0;
  } catch (const rotorlab::config::ConfigError& e) {
    spdlog::critical("configuration refused: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
