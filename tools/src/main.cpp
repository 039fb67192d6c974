// rotorlab: the command-line DDS client of rotorlabd, and the plant model tools. See docs/cli.md.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "commands.hpp"
#include "rotorlab/config/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rotorlab - watch and command rotorlab rigs over DDS"};
  app.require_subcommand(1);
  rotorlab::tools::ConnectOptions connect;
  auto add_connect = [&connect](CLI::App* sub) {
    sub->add_option("-c,--config", connect.config_path, "deployment file (rig name, DDS domain, loopback)");
    sub->add_option("--domain", connect.domain, "DDS domain id")->check(CLI::Range(0, 230));
    sub->add_flag("--loopback", connect.loopback, "loopback-only DDS (interface lo, peer 127.0.0.1)");
    sub->add_option("--rig", connect.rig, "only this rig");
    sub->add_option("--timeout", connect.timeout_s, "seconds to wait for the rig to answer")->check(CLI::PositiveNumber);
  };

  rotorlab::tools::MonitorOptions monitor;
  auto* mon = app.add_subcommand("monitor", "live view of a rig's outputs, references and inputs");
  add_connect(mon);
  mon->add_option("--count", monitor.count, "exit after N State samples")->check(CLI::NonNegativeNumber);
  mon->add_flag("--json", monitor.json, "print State samples as JSON lines");
  mon->add_option("--seconds", monitor.seconds, "exit after this many seconds")->check(CLI::NonNegativeNumber);

  bool status_json = false;
  auto* status = app.add_subcommand("status", "print the rig's Status once");
  add_connect(status);
  status->add_flag("--json", status_json, "print as JSON");

  rotorlab::tools::CommandOptions timing_reset;
  timing_reset.verb = "timing_reset";
  auto* timing = app.add_subcommand("timing", "the executive's timing statistics");
  timing->require_subcommand(1);
  auto* timing_reset_cmd = timing->add_subcommand("reset", "clear the timing histograms at the next cycle boundary");
  add_connect(timing_reset_cmd);
  timing_reset_cmd->add_flag("--json", timing_reset.json, "print the reply as JSON");

  // Model tools: no rig, no DDS.
  rotorlab::tools::PlantOptions plant;
  auto* plant_cmd = app.add_subcommand("plant", "the plant models: info, linearize, trim");
  plant_cmd->require_subcommand(1);
  auto add_plant = [&plant](CLI::App* sub) {
    sub->add_option("plant", plant.plant, "trms | ce150 | quadrotor")->required();
    sub->add_option("-c,--config", plant.config_path, "take the plant table (options, nominal, scale) from this deployment");
    sub->add_option("--set", plant.sets, "option key=value (e.g. model=TA), or nominal.NAME=value / scale.NAME=factor; repeatable");
    sub->add_flag("--json", plant.json, "print as JSON");
  };
  auto* plant_info = plant_cmd->add_subcommand("info", "states, inputs, outputs, limits and parameter values");
  add_plant(plant_info);
  std::vector<double> lin_x, lin_u;
  auto* plant_lin = plant_cmd->add_subcommand("linearize", "A, B, C, D at (x, u) by central differences");
  add_plant(plant_lin);
  plant_lin->add_option("--x", lin_x, "state, comma-separated (default: zeros)")->delimiter(',');
  plant_lin->add_option("--u", lin_u, "input, comma-separated (default: zeros)")->delimiter(',');
  std::optional<double> trim_elevation, trim_altitude;
  auto* plant_trim = plant_cmd->add_subcommand("trim", "an equilibrium (x*, u*): TRMS hover, CE-150 eq. 2.14, quadrotor hover");
  add_plant(plant_trim);
  plant_trim->add_option("--elevation", trim_elevation, "elevation [rad] (trms, ce150)");
  plant_trim->add_option("--altitude", trim_altitude, "altitude [m] (quadrotor)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (mon->parsed()) return rotorlab::tools::RunMonitor(connect, monitor);
    if (status->parsed()) return rotorlab::tools::RunStatus(connect, status_json);
    if (timing_reset_cmd->parsed()) return rotorlab::tools::RunCommand(connect, timing_reset);
    if (plant_info->parsed()) return rotorlab::tools::RunPlantInfo(plant);
    if (plant_lin->parsed()) return rotorlab::tools::RunPlantLinearize(plant, lin_x, lin_u);
    if (plant_trim->parsed()) return rotorlab::tools::RunPlantTrim(plant, trim_elevation, trim_altitude);
  } catch (const rotorlab::config::ConfigError& e) {
    std::fprintf(stderr, "rotorlab: configuration refused: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "rotorlab: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rotorlab: %s\n", e.what());
    return 1;
  }
  return 1;
}
