// rotorlab-preflight: the process `rotorlab controller check` runs a plugin in (docs/sdk.md). Its
// own malloc and lock definitions (rt_path_guard.cpp) count what the plugin's update does; a plugin
// that takes the whole process down is reported by the parent. Exit 0: passed, 1: failed, 2: usage.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "rotorlab/preflight/preflight.hpp"
#include "rt_path_guard.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rotorlab-preflight: check a controller plugin offline (rotorlab controller check)"};
  rotorlab::preflight::Options o;
  std::string params;
  bool json = false;
  app.add_option("library", o.library, "the plugin file (.so)")->required();
  app.add_option("-c,--config", o.deployment, "the deployment whose rig and plant the check uses")->required();
  app.add_option("--controller", o.controller, "start from this [controllers.NAME]'s parameters of the deployment");
  app.add_option("--params", params, "k=v,k=v (arrays as [a,b]), over --controller's");
  app.add_option("--seconds", o.seconds, "closed-loop duration [s]")->check(CLI::Range(0.01, 3600.0));
  app.add_option("--reference", o.reference, "the step's reference, one value per output")->delimiter(',');
  app.add_option("--from", o.from_outputs, "start at rest at these outputs, one value per output (the daemon's swap preflight: the rig's current state)")->delimiter(',');
  app.add_option("--hang-ms", o.hang_ms, "a call longer than this is a hang [ms]")->check(CLI::Range(1.0, 60000.0));
  app.add_option("--csv", o.csv_path, "write the closed loop (t, true outputs, references, inputs) to this CSV file");
  app.add_flag("--json", json, "print the report as JSON");
  CLI11_PARSE(app, argc, argv);
  try {
    o.params = rotorlab::preflight::ParseParams(params);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rotorlab controller check: %s\n", e.what());
    return 2;
  }
  const rotorlab::preflight::Report report = rotorlab::preflight::Run(o, rotorlab::preflight::RtPathGuardHooks());
  const std::string text = json ? rotorlab::preflight::ReportJson(report) + "\n" : rotorlab::preflight::ReportText(report);
  std::fwrite(text.data(), 1, text.size(), stdout);
  return report.passed ? 0 : 1;
}
