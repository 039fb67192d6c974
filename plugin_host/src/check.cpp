#include "rotorlab/host/check.hpp"

#include <stdexcept>

#include "rotorlab/host/plugin_host.hpp"
#include "rotorlab/plants/deployment_plant.hpp"

namespace rotorlab::host {

std::vector<CheckedController> CheckDeployment(const config::Deployment& deployment, const std::vector<std::string>& controllers, const std::string& plugin_dir) {
  config::Deployment d = deployment;
  const auto plant = plants::MakeDeploymentPlant(d);
  plants::ResolveEnvelope(d, *plant);  // references outside the rig's envelope are refused here, too
  const RigShape rig = RigShapeOf(d, *plant);
  PluginLoader loader(PluginSearchPath(d, plugin_dir));
  std::vector<std::string> names = controllers;
  if (names.empty()) {
    for (const auto& c : d.controllers) names.push_back(c.name);
  }
  std::vector<CheckedController> out;
  for (const auto& name : names) {
    const config::ControllerConfig* c = d.FindController(name);
    if (c == nullptr) throw std::runtime_error("no controller '" + name + "' in " + d.path);
    try {
      const ControllerInstance instance(loader.Load(c->plugin), rig, *c);
      out.push_back({name, c->plugin, instance.table().version});
    } catch (const std::exception& e) {
      throw std::runtime_error("controller '" + name + "' refused its configuration: " + e.what());
    }
  }
  return out;
}

}  // namespace rotorlab::host
