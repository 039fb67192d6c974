// rotorlab-comedi: a real rig through a Comedi DAQ card (issue 8, docs/hardware.md). The same
// iceoryx interface as rotorlab-sim: a SensorSample every period on absolute deadlines, the newest
// ActuatorCommand applied, the rig's safe output when commands stop for comedi.command_timeout_ms,
// at SIGTERM and on exit.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>

#include "hardware_io.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/common/logging.hpp"
#include "rotorlab/common/signals.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/config/error.hpp"
#include "rotorlab/ipc/iox_channels.hpp"
#include "rotorlab/plants/deployment_plant.hpp"
#include "rotorlab/rt/periodic_timer.hpp"
#include "rotorlab/rt/rt_setup.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rotorlab-comedi - a rotorlab rig on a Comedi DAQ card"};
  std::string config_path;
  double duration_s = 0.0;
  app.add_option("-c,--config", config_path, "deployment TOML file with a [comedi] table")->required();
  app.add_option("--duration", duration_s, "stop by itself after this many seconds (0: until signalled)")->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  rotorlab::logging::Configure("rotorlab-comedi", {});
  rotorlab::InstallTerminationHandler();
  try {
    const auto d = rotorlab::config::LoadDeployment(config_path);
    rotorlab::logging::Configure("rotorlab-comedi", {d.log.level, d.log.target});
    if (!d.comedi.present) throw rotorlab::config::ConfigError(d.path, 1, "comedi", "missing table [comedi] (the card, its channels: docs/hardware.md)");
    const auto plant = rotorlab::plants::MakeDeploymentPlant(d);
    auto daq = rotorlab::comedi::OpenComedi(d.comedi.device);
    rotorlab::comedi::HardwareIo io(d.comedi, *daq, *plant);
    rotorlab::ipc::InitIceoryxRuntime("rotorlab-comedi", d.rig.name);
    rotorlab::ipc::IoxPublisher<rotorlab::ipc::SensorSample> sensor_pub(d.rig.name, "SensorSample");
    rotorlab::ipc::IoxSubscriber<rotorlab::ipc::ActuatorCommand> command_sub(d.rig.name, "ActuatorCommand");
    rotorlab::rt::RtRequest request;
    request.priority = d.rt.priority > 1 ? d.rt.priority - 1 : 0;  // just below the daemon
    const auto report = rotorlab::rt::ApplyRtRequest(request);
    spdlog::info("rig '{}' on {}: {} inputs, {} outputs, {} Hz; {}", d.rig.name, d.comedi.device, d.comedi.inputs.size(), d.comedi.outputs.size(),
                 d.comedi.rate_hz, report.Summary());

    const auto n_y = static_cast<uint32_t>(plant->num_outputs()), n_u = static_cast<uint32_t>(plant->num_inputs());
    rotorlab::rt::PeriodicTimer timer(static_cast<int64_t>(std::llround(1e9 / d.comedi.rate_hz)));
    rotorlab::ipc::ActuatorCommand command;
    uint64_t last_seq = 0, samples = 0, commands = 0, timeouts = 0, read_errors = 0, write_errors = 0;
    bool in_timeout = true;
    const int64_t start_ns = rotorlab::MonotonicNowNs();
    timer.Start();
    while (!rotorlab::TerminationRequested() && !(duration_s > 0 && rotorlab::MonotonicNowNs() - start_ns >= static_cast<int64_t>(duration_s * 1e9))) {
      const auto wake = timer.Wait();
      const double* u = nullptr;
      if (command_sub.TakeNewest(command) && command.seq != last_seq && command.n == n_u) {
        last_seq = command.seq;
        u = command.u;
        ++commands;
      }
      rotorlab::ipc::SensorSample sample;
      sample.seq = ++samples;
      sample.t_sample_ns = wake.woke_ns;
      sample.n = n_y;
      const auto r = io.Step(wake.woke_ns, u, sample.y);
      (void)sensor_pub.Publish(sample);
      read_errors += static_cast<uint64_t>(r.read_errors);
      write_errors += static_cast<uint64_t>(r.write_errors);
      if (r.timed_out && !in_timeout && commands > 0) ++timeouts;
      in_timeout = r.timed_out;
    }
    const int final_errors = io.ApplySafe();
    rotorlab::json::Writer w;
    w.BeginObject().Key("event").String("exit").Key("rig").String(d.rig.name).Key("samples").Unsigned(samples).Key("commands").Unsigned(commands);
    w.Key("command_timeouts").Unsigned(timeouts).Key("read_errors").Unsigned(read_errors).Key("write_errors").Unsigned(write_errors);
    w.Key("safe_output_written").Bool(final_errors == 0).EndObject();
    std::printf("%s\n", w.str().c_str());
    return final_errors == 0 ? 0 : 1;
  } catch (const rotorlab::config::ConfigError& e) {
    spdlog::critical("configuration refused: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
