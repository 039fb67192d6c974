// `rotorlab design CONFIG --controller NAME [--json]`: create and configure the controller exactly
// as rotorlabd would (the same plugin, loaded by name from the same directory, with the rig's
// dimensions and limits from the deployment's plant) and print what its configure synthesized,
// as the plugin reports it (ABI `describe`). No daemon, no RouDi, no DDS.
#include <cstdio>

#include "commands.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/host/plugin_host.hpp"
#include "rotorlab/plants/deployment_plant.hpp"

namespace rotorlab::tools {

int RunDesign(const std::string& config_path, const std::string& controller, const std::string& what, bool json) {
  const config::Deployment d = config::LoadDeployment(config_path);
  const config::ControllerConfig* c = d.FindController(controller);
  if (c == nullptr) {
    std::string known;
    for (const auto& k : d.controllers) known += (known.empty() ? "" : ", ") + k.name;
    std::fprintf(stderr, "rotorlab design: no controller '%s' in %s (configured: %s)\n", controller.c_str(), config_path.c_str(), known.c_str());
    return 1;
  }
  const auto plant = plants::MakeDeploymentPlant(d);
  const host::RigShape rig = host::RigShapeOf(d, *plant);
  host::PluginLoader loader(host::PluginSearchPath(d));
  const host::ControllerInstance instance(loader.Load(c->plugin), rig, *c);
  const std::string report = instance.Describe(what);
  if (report.empty()) {
    std::fprintf(stderr, "rotorlab design: controller '%s' (plugin %s) has no '%s' report\n", controller.c_str(), c->plugin.c_str(), what.c_str());
    return 3;
  }
  if (!json) std::printf("controller '%s' (plugin %s %s), %s:\n", controller.c_str(), c->plugin.c_str(), instance.table().version, what.c_str());
  std::printf("%s\n", report.c_str());
  return 0;
}

}  // namespace rotorlab::tools
