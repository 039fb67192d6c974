#pragma once
// The controllers the command side owns (docs/architecture.md): every instance the daemon
// created (the active one, candidates, the warm previous one, scheduled swaps' instances), the
// plugin loader they come from, and each controller's parameter history. The RT thread only ever
// holds pointers into it; an instance is destroyed here, after the RT thread handed it back.
//
// Not realtime-safe; the command side's (serialised by the CommandService, or construction).

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rotorlab/common/setting.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/host/plugin_host.hpp"

namespace rotorlab::daemon {

class ControllerStore {
 public:
  /// `plugin_dirs`: the search path plugins are loaded from (host::PluginSearchPath). Each
  /// configured controller's history starts with its [controllers.NAME.params].
  ControllerStore(const config::Deployment& deployment, host::RigShape rig, const std::vector<std::string>& plugin_dirs);

  /// Load (a rebuilt file is a new library), create and configure an instance of `cfg` with its
  /// newest parameters. @throws what the plugin host throws.
  host::ControllerInstance* Create(const config::ControllerConfig& cfg);
  /// A throwaway instance of `cfg` configured with `params` (to check them, or to show a schema).
  /// @throws what the plugin host throws.
  std::unique_ptr<host::ControllerInstance> Probe(const config::ControllerConfig& cfg, const std::vector<Setting>& params);
  /// The plugin file Create would load for `cfg`. @throws std::runtime_error.
  [[nodiscard]] std::string PluginFile(const config::ControllerConfig& cfg) const { return loader_->Find(cfg.plugin); }
  /// Destroy an instance the RT thread handed back (its library unloaded if it was the last user).
  /// Unknown pointers are ignored.
  void Destroy(host::ControllerInstance* instance);
  /// The live instance named `name` (retired ones destroyed first), or null.
  [[nodiscard]] host::ControllerInstance* Find(const std::string& name) const;

  /// Parameter sets of `name`, oldest first; the last is in effect (or applies at its next swap).
  [[nodiscard]] std::vector<std::vector<Setting>>& history(const std::string& name) { return history_[name]; }
  [[nodiscard]] const host::RigShape& rig() const noexcept { return rig_; }

 private:
  host::RigShape rig_;
  std::unique_ptr<host::PluginLoader> loader_;
  std::vector<std::unique_ptr<host::ControllerInstance>> instances_;
  std::map<std::string, std::vector<std::vector<Setting>>> history_;
};

}  // namespace rotorlab::daemon
