#pragma once
// Loads a controller plugin by name from the configured plugin directory with dlopen, checks its
// ABI version and dimensions against the rig, and creates and configures an instance.
// Everything here is configuration time (non-RT) except the Activate/Update calls through
// ControllerInstance, which are realtime-safe as far as the plugin honours its contract.

#include <string>
#include <vector>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/plugin_api.h"

namespace rotorlab::daemon {

struct RigShape {
  std::string rig_name;
  std::string plant;
  uint32_t n_y = 0, n_r = 0, n_u = 0;
  double period_s = 0.001;
  std::vector<double> u_min, u_max;
};

/// A loaded shared object (dlclose on destruction).
class PluginLibrary {
 public:
  /// @throws std::runtime_error naming the file and what is wrong (missing file, dlopen error,
  /// missing entry symbol, wrong ABI version, truncated table).
  PluginLibrary(const std::string& plugin_dir, const std::string& plugin_name);
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  [[nodiscard]] const rl_plugin_v1& table() const noexcept { return *table_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  void* handle_ = nullptr;
  const rl_plugin_v1* table_ = nullptr;
};

/// One created and configured controller instance.
class ControllerInstance {
 public:
  /// @throws std::runtime_error on dimension mismatch or a failing create/configure.
  ControllerInstance(const PluginLibrary& library, const RigShape& rig, const config::ControllerConfig& config);
  ~ControllerInstance();
  ControllerInstance(const ControllerInstance&) = delete;
  ControllerInstance& operator=(const ControllerInstance&) = delete;

  /// RT.
  rl_status Activate(const rl_seed& seed) noexcept { return table_->activate(instance_, &seed); }
  /// RT.
  rl_status Update(const rl_update_in& in, rl_update_out& out) noexcept { return table_->update(instance_, &in, &out); }
  /// Non-RT.
  void Deactivate() noexcept { table_->deactivate(instance_); }

  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  const rl_plugin_v1* table_;
  rl_instance* instance_ = nullptr;
  std::string name_;
  RigShape rig_;  // owns the limit arrays the plugin's rl_rig_info points into
};

/// Default plugin directory: <dir of this executable>/../lib/rotorlab/plugins.
std::string DefaultPluginDir();

}  // namespace rotorlab::daemon
