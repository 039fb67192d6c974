#pragma once
// Loading controller plugins (docs/architecture.md §3, issue 5). A plugin is named, never given as a path:
// <plugin_dir>/librotorlab_<name>.so. Each load copies the file to a unique private path before
// dlopen (and unlinks the copy once mapped), so a rebuilt .so is a new library on the next load
// while instances of the old one keep running; a cache keyed by the file's size and mtime reuses an
// unchanged library. ABI version, symbols, table size and dimensions are checked against the rig,
// each failure a clear error.
//
// Everything here is configuration time (non-RT) except ControllerInstance's Activate, Update and
// ApplyParams, which are realtime-safe as far as the plugin honours its contract.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rotorlab/common/setting.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/plants/plant.hpp"
#include "rotorlab/plugin_api.h"

namespace rotorlab::host {

struct RigShape {
  std::string rig_name;
  std::string plant;
  uint32_t n_y = 0, n_r = 0, n_u = 0;
  double period_s = 0.001;
  std::vector<double> u_min, u_max;
  /// The plant's parameters for a plugin that declares plugin::kPlantParametersKey:
  /// "plant=trms;model=TB;l_m=0.236;...", after the deployment's nominal, scale and includes.
  std::string plant_parameters;
};

/// The rig as the deployment's plant defines it (outputs, references and inputs, their limits,
/// the executive's period). Not realtime-safe.
RigShape RigShapeOf(const config::Deployment& deployment, const plants::Plant& plant);

/// A loaded shared object (dlclose on destruction, off the RT thread).
class PluginLibrary {
 public:
  /// Copies `source` to a unique file in `private_dir`, dlopens the copy and checks the table.
  /// @throws std::runtime_error naming the file and what is wrong.
  PluginLibrary(const std::string& source, const std::string& private_dir, const std::string& plugin_name);
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  [[nodiscard]] const rl_plugin& table() const noexcept { return *table_; }
  [[nodiscard]] const std::string& path() const noexcept { return source_; }
  [[nodiscard]] bool supports_params() const noexcept { return table_->prepare_params != nullptr; }

 private:
  std::string source_;
  void* handle_ = nullptr;
  const rl_plugin* table_ = nullptr;
};

/// Loads libraries by plugin name from a search path of directories (the first that has
/// librotorlab_<name>.so wins), reusing an unchanged file's library.
class PluginLoader {
 public:
  /// @throws std::runtime_error if the private directory cannot be created.
  explicit PluginLoader(std::vector<std::string> plugin_dirs);
  explicit PluginLoader(std::string plugin_dir) : PluginLoader(std::vector<std::string>{std::move(plugin_dir)}) {}
  ~PluginLoader();
  PluginLoader(const PluginLoader&) = delete;
  PluginLoader& operator=(const PluginLoader&) = delete;

  /// @throws std::runtime_error (bad name, missing file, dlopen, symbols, ABI).
  std::shared_ptr<PluginLibrary> Load(const std::string& plugin_name);
  /// The file Load would load, without loading it. @throws std::runtime_error (bad name, no file).
  [[nodiscard]] std::string Find(const std::string& plugin_name) const;
  [[nodiscard]] const std::vector<std::string>& plugin_dirs() const noexcept { return plugin_dirs_; }

 private:
  struct Entry {
    int64_t mtime_ns = 0;
    uint64_t size = 0;
    std::weak_ptr<PluginLibrary> library;
  };
  std::vector<std::string> plugin_dirs_;
  std::string private_dir_;
  std::map<std::string, Entry> cache_;
};

/// One created and configured controller instance; keeps its library loaded.
class ControllerInstance {
 public:
  /// `params` replaces the config's parameter list (live changes); nullptr = the config's.
  /// @throws std::runtime_error on dimension mismatch or a failing create/configure.
  ControllerInstance(std::shared_ptr<PluginLibrary> library, const RigShape& rig, const config::ControllerConfig& config,
                     const std::vector<Setting>* params = nullptr);
  ~ControllerInstance();
  ControllerInstance(const ControllerInstance&) = delete;
  ControllerInstance& operator=(const ControllerInstance&) = delete;

  /// RT.
  rl_status Activate(const rl_seed& seed) noexcept { return table_->activate(instance_, &seed); }
  /// RT.
  rl_status Update(const rl_update_in& in, rl_update_out& out) noexcept { return table_->update(instance_, &in, &out); }
  /// Non-RT. Nothing for a quarantined instance.
  void Deactivate() noexcept {
    if (!quarantined()) table_->deactivate(instance_);
  }

  /// RT-safe. This instance crashed or hung: its code is never called again (not deactivate, not
  /// destroy), and its library is never unloaded, since its state cannot be trusted.
  void Quarantine() noexcept { quarantined_.store(true, std::memory_order_release); }
  [[nodiscard]] bool quarantined() const noexcept { return quarantined_.load(std::memory_order_acquire); }

  /// Non-RT. Validate and prepare a complete parameter set. @throws std::runtime_error with the
  /// plugin's reason (or "does not take live parameters").
  rl_param_block* PrepareParams(const std::vector<Setting>& params);
  /// `params` and, if the plugin declares plugin::kPlantParametersKey, the rig's plant parameters.
  /// @throws std::runtime_error if `params` sets that key itself.
  [[nodiscard]] std::vector<Setting> WithPlantParameters(const std::vector<Setting>& params) const;
  /// RT. Exchange parameters with the block (applying it again rolls back).
  void ApplyParams(rl_param_block* block, const rl_seed& seed) noexcept { table_->apply_params(instance_, block, &seed); }
  /// Non-RT. Nothing for a quarantined instance (the block is leaked with it).
  void ReleaseParams(rl_param_block* block) noexcept {
    if (!quarantined()) table_->release_params(instance_, block);
  }

  /// Non-RT. The plugin's JSON report of `what` ("design"); "" if it has none.
  [[nodiscard]] std::string Describe(const std::string& what) const;

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const std::string& plugin() const noexcept { return plugin_; }
  [[nodiscard]] const rl_plugin& table() const noexcept { return *table_; }
  /// The plugin file this instance was loaded from.
  [[nodiscard]] const std::string& library_path() const noexcept { return library_->path(); }
  [[nodiscard]] const std::vector<Setting>& params() const noexcept { return params_; }
  void set_params(std::vector<Setting> params) { params_ = std::move(params); }

 private:
  std::shared_ptr<PluginLibrary> library_;
  const rl_plugin* table_;
  rl_instance* instance_ = nullptr;
  std::string name_, plugin_;
  std::vector<Setting> params_;  // the effective parameters (config, then live changes)
  RigShape rig_;                 // owns the limit arrays the plugin's rl_rig_info points into
  std::atomic<bool> quarantined_{false};
};

/// Default plugin directory: <dir of this executable>/../lib/rotorlab/plugins.
std::string DefaultPluginDir();

/// Where a deployment's plugins are searched, in order: `override_dir` (a program's --plugin-dir),
/// else executive.plugin_dir, else DefaultPluginDir(); then [plugins] dirs. Duplicates dropped.
std::vector<std::string> PluginSearchPath(const config::Deployment& deployment, const std::string& override_dir = "");

}  // namespace rotorlab::host
