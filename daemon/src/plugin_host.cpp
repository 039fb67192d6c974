#include "rotorlab/daemon/plugin_host.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <stdexcept>

namespace rotorlab::daemon {
namespace {

bool IsPluginName(const std::string& name) {
  if (name.empty() || name.size() > 48) return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  }
  return true;
}

}  // namespace

std::string DefaultPluginDir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "lib/rotorlab/plugins";
  return (exe.parent_path().parent_path() / "lib" / "rotorlab" / "plugins").string();
}

PluginLibrary::PluginLibrary(const std::string& plugin_dir, const std::string& plugin_name) {
  // A plugin is named, never given as a path, so nothing outside the plugin directory loads.
  if (!IsPluginName(plugin_name)) throw std::runtime_error("plugin name '" + plugin_name + "' is not of [a-z0-9_-]");
  path_ = (std::filesystem::path(plugin_dir) / ("librotorlab_" + plugin_name + ".so")).string();
  if (!std::filesystem::exists(path_)) {
    throw std::runtime_error("plugin '" + plugin_name + "': no file " + path_ + " (plugin directory " + plugin_dir + ")");
  }
  handle_ = dlopen(path_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle_ == nullptr) throw std::runtime_error("plugin '" + plugin_name + "': dlopen failed: " + dlerror());
  auto* entry = reinterpret_cast<rl_plugin_entry_fn>(dlsym(handle_, RL_PLUGIN_ENTRY_SYMBOL));
  if (entry == nullptr) {
    dlclose(handle_);
    throw std::runtime_error("plugin '" + plugin_name + "': " + path_ + " does not export " + RL_PLUGIN_ENTRY_SYMBOL);
  }
  table_ = entry();
  std::string problem;
  if (table_ == nullptr) problem = "entry returned no table";
  else if (table_->abi_version != RL_PLUGIN_ABI_VERSION)
    problem = "ABI version " + std::to_string(table_->abi_version) + ", this rotorlabd speaks " + std::to_string(RL_PLUGIN_ABI_VERSION);
  else if (table_->struct_size < sizeof(rl_plugin_v1)) problem = "function table is truncated";
  else if (!table_->create || !table_->configure || !table_->activate || !table_->update || !table_->deactivate || !table_->destroy)
    problem = "function table has null entries";
  if (!problem.empty()) {
    dlclose(handle_);
    throw std::runtime_error("plugin '" + plugin_name + "' (" + path_ + "): " + problem);
  }
}

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

ControllerInstance::ControllerInstance(const PluginLibrary& library, const RigShape& rig, const config::ControllerConfig& config)
    : table_(&library.table()), name_(config.name), rig_(rig) {
  const auto check = [&](const char* what, uint32_t wanted, uint32_t have) {
    if (wanted != 0 && wanted != have) {
      throw std::runtime_error("controller '" + config.name + "' (plugin " + table_->name + ") needs " + std::to_string(wanted) + " " +
                               what + ", rig '" + rig.rig_name + "' has " + std::to_string(have));
    }
  };
  check("outputs", table_->n_y, rig.n_y);
  check("references", table_->n_r, rig.n_r);
  check("inputs", table_->n_u, rig.n_u);

  const rl_rig_info info{rig_.rig_name.c_str(), rig_.plant.c_str(), rig_.n_y, rig_.n_r, rig_.n_u, rig_.period_s, rig_.u_min.data(), rig_.u_max.data()};
  std::array<char, 512> err{};
  instance_ = table_->create(&info, err.data(), err.size());
  if (instance_ == nullptr) throw std::runtime_error("controller '" + config.name + "': create failed: " + err.data());

  // The parameter block the plugin sees points into config, which outlives this call.
  std::vector<rl_param> params;
  params.reserve(config.params.size());
  for (const auto& p : config.params) {
    rl_param c{};
    c.key = p.key.c_str();
    if (const auto* d = std::get_if<double>(&p.value)) {
      c.kind = RL_PARAM_NUMBER;
      c.number = *d;
    } else if (const auto* b = std::get_if<bool>(&p.value)) {
      c.kind = RL_PARAM_BOOL;
      c.boolean = *b ? 1 : 0;
    } else if (const auto* s = std::get_if<std::string>(&p.value)) {
      c.kind = RL_PARAM_STRING;
      c.text = s->c_str();
    } else if (const auto* v = std::get_if<std::vector<double>>(&p.value)) {
      c.kind = RL_PARAM_NUMBERS;
      c.numbers = v->data();
      c.count = v->size();
    }
    params.push_back(c);
  }
  const rl_status st = table_->configure(instance_, params.data(), params.size(), err.data(), err.size());
  if (st != RL_OK) {
    table_->destroy(instance_);
    instance_ = nullptr;
    throw std::runtime_error("controller '" + config.name + "': configure failed: " + err.data());
  }
}

ControllerInstance::~ControllerInstance() {
  if (instance_ != nullptr) table_->destroy(instance_);
}

}  // namespace rotorlab::daemon
