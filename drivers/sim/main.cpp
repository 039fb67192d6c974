// rotorlab-sim: the simulated rig as a driver process. Publishes SensorSample over iceoryx at the
// configured rate in real time, applies ActuatorCommand with a zero-order hold, and falls back to
// the rig's safe output when commands stop (design.md §1). See docs/simulator.md.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>

#include "rotorlab/common/json.hpp"
#include "rotorlab/common/signals.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/config/error.hpp"
#include "rotorlab/ipc/iox_channels.hpp"
#include "rotorlab/rt/periodic_timer.hpp"
#include "rotorlab/rt/rt_setup.hpp"
#include "simulator.hpp"

namespace {

// The last line the simulator prints: what it applied last, for tests and operators.
void PrintExitSummary(const std::string& rig, const rotorlab::sim::Simulator& sim, const rotorlab::ipc::ActuatorCommand& last,
                      bool any_command, uint64_t samples) {
  rotorlab::json::Writer w;
  w.BeginObject().Key("event").String("exit").Key("rig").String(rig).Key("t").Number(sim.time_s()).Key("samples").Unsigned(samples);
  w.Key("last_command");
  if (any_command) {
    w.BeginObject().Key("seq").Unsigned(last.seq).Key("u").Numbers(std::span<const double>(last.u, last.n));
    w.Key("safe").Bool((last.flags & rotorlab::ipc::kCommandSafe) != 0).Key("final").Bool((last.flags & rotorlab::ipc::kCommandFinal) != 0);
    w.EndObject();
  } else {
    w.Null();
  }
  w.Key("applied_u").Numbers(sim.applied_input()).Key("command_timeout").Bool(sim.in_timeout());
  w.Key("state").Numbers(sim.state()).EndObject();
  std::printf("%s\n", w.str().c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorlab-sim - simulated rig (nonlinear plant + sensors) over iceoryx"};
  std::string config_path;
  double duration_s = 0.0;
  app.add_option("-c,--config", config_path, "deployment TOML file")->required();
  app.add_option("--duration", duration_s, "stop by itself after this many seconds of simulated time (0: until signalled)");
  CLI11_PARSE(app, argc, argv);
  // Logs go to stderr (journald takes both); stdout carries only machine-readable output.
  spdlog::set_default_logger(spdlog::stderr_color_mt("rotorlab-sim"));
  spdlog::set_pattern("[%H:%M:%S.%e] [rotorlab-sim] [%^%l%$] %v");
  rotorlab::InstallTerminationHandler();

  try {
    const auto deployment = rotorlab::config::LoadDeployment(config_path);
    rotorlab::sim::Simulator sim(deployment);
    const std::string& rig = deployment.rig.name;

    rotorlab::ipc::InitIceoryxRuntime("rotorlab-sim", rig);
    rotorlab::ipc::IoxPublisher<rotorlab::ipc::SensorSample> sensor_pub(rig, "SensorSample");
    rotorlab::ipc::IoxSubscriber<rotorlab::ipc::ActuatorCommand> command_sub(rig, "ActuatorCommand");

    // The simulator runs just below the daemon's RT priority, unpinned.
    rotorlab::rt::RtRequest request;
    request.priority = deployment.rt.priority > 1 ? deployment.rt.priority - 1 : 0;
    request.lock_memory = false;
    const auto report = rotorlab::rt::ApplyRtRequest(request);
    spdlog::info("rig '{}' ({}), {} Hz, RK4 step {} s; {}", rig, sim.plant().name(), deployment.sim.rate_hz, deployment.sim.step_s, report.Summary());

    const auto period_ns = static_cast<int64_t>(std::llround(1e9 / deployment.sim.rate_hz));
    const double period_s = 1e-9 * static_cast<double>(period_ns);
    rotorlab::rt::PeriodicTimer timer(period_ns);
    rotorlab::ipc::ActuatorCommand command;
    rotorlab::ipc::ActuatorCommand last_command;
    bool any_command = false;
    uint64_t last_command_seq = 0;
    uint64_t seq = 0;
    const auto n_y = static_cast<uint32_t>(sim.plant().num_outputs());
    timer.Start();
    while (!rotorlab::TerminationRequested() && !(duration_s > 0 && sim.time_s() >= duration_s)) {
      const auto wake = timer.Wait();
      if (command_sub.TakeNewest(command) && command.seq != last_command_seq) {
        last_command_seq = command.seq;
        last_command = command;
        if (!any_command) spdlog::info("first actuator command received");
        any_command = true;
        sim.ApplyCommand(std::span<const double>(command.u, command.n), wake.woke_ns);
        if ((command.flags & rotorlab::ipc::kCommandFinal) != 0) spdlog::info("daemon stopped; holding its final (safe) command");
      }
      if (sim.CheckCommandTimeout(wake.woke_ns)) {
        spdlog::warn("no actuator command for {} ms: safe output applied", deployment.sim.command_timeout_ms);
      }
      sim.Advance(period_s);
      rotorlab::ipc::SensorSample sample;
      sample.seq = ++seq;
      sample.t_sample_ns = rotorlab::MonotonicNowNs();
      sample.n = n_y;
      sim.Sense(std::span<double>(sample.y, n_y));
      (void)sensor_pub.Publish(sample);
    }
    PrintExitSummary(rig, sim, last_command, any_command, seq);
    return 0;
  } catch (const rotorlab::config::ConfigError& e) {
    spdlog::critical("configuration refused: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
