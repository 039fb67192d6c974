// rotorlab: the command-line DDS client of rotorlabd. See docs/cli.md.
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

  CLI11_PARSE(app, argc, argv);
  try {
    if (mon->parsed()) return rotorlab::tools::RunMonitor(connect, monitor);
    if (status->parsed()) return rotorlab::tools::RunStatus(connect, status_json);
  } catch (const rotorlab::config::ConfigError& e) {
    std::fprintf(stderr, "rotorlab: configuration refused: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rotorlab: %s\n", e.what());
    return 1;
  }
  return 1;
}
