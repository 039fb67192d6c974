#include "rotorlab/daemon/controller_store.hpp"

#include <algorithm>

namespace rotorlab::daemon {

ControllerStore::ControllerStore(const config::Deployment& deployment, host::RigShape rig, const std::vector<std::string>& plugin_dirs)
    : rig_(std::move(rig)), loader_(std::make_unique<host::PluginLoader>(plugin_dirs)) {
  for (const auto& c : deployment.controllers) history_[c.name].push_back(c.params);
}

host::ControllerInstance* ControllerStore::Create(const config::ControllerConfig& cfg) {
  instances_.push_back(std::make_unique<host::ControllerInstance>(loader_->Load(cfg.plugin), rig_, cfg, &history_[cfg.name].back()));
  return instances_.back().get();
}

std::unique_ptr<host::ControllerInstance> ControllerStore::Probe(const config::ControllerConfig& cfg, const std::vector<Setting>& params) {
  return std::make_unique<host::ControllerInstance>(loader_->Load(cfg.plugin), rig_, cfg, &params);
}

void ControllerStore::Destroy(host::ControllerInstance* instance) {
  const auto it = std::find_if(instances_.begin(), instances_.end(), [&](const auto& p) { return p.get() == instance; });
  if (it == instances_.end()) return;
  (*it)->Deactivate();
  instances_.erase(it);
}

host::ControllerInstance* ControllerStore::Find(const std::string& name) const {
  const auto it = std::find_if(instances_.begin(), instances_.end(), [&](const auto& p) { return p->name() == name; });
  return it != instances_.end() ? it->get() : nullptr;
}

}  // namespace rotorlab::daemon
