#include "rotorlab/host/plugin_host.hpp"

#include "rotorlab/common/number_text.hpp"
#include "rotorlab/plants/plant_factory.hpp"
#include "rotorlab/plugin.hpp"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <variant>
#include <array>
#include <atomic>
#include <filesystem>
#include <stdexcept>

namespace rotorlab::host {
namespace {

bool IsPluginName(const std::string& name) {
  if (name.empty() || name.size() > 48) return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  }
  return true;
}

std::vector<rl_param> ToAbi(const std::vector<Setting>& settings) {
  std::vector<rl_param> params;
  params.reserve(settings.size());
  for (const auto& p : settings) {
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
  return params;
}

std::atomic<uint64_t> g_copies{0};

}  // namespace

RigShape RigShapeOf(const config::Deployment& deployment, const plants::Plant& plant) {
  RigShape rig;
  rig.rig_name = deployment.rig.name;
  rig.plant = deployment.rig.plant;
  rig.n_y = rig.n_r = static_cast<uint32_t>(plant.num_outputs());
  rig.n_u = static_cast<uint32_t>(plant.num_inputs());
  rig.period_s = 1.0 / deployment.executive.rate_hz;
  {
    std::string text = "plant=" + deployment.rig.plant + ";model=";
    for (const Setting& o : deployment.plant.options) {
      if (o.key == "model" && std::holds_alternative<std::string>(o.value)) text += std::get<std::string>(o.value);
    }
    if (text.back() == '=') text += plants::DefaultModel(deployment.rig.plant);
    for (const auto& p : plants::BuildPlant(deployment.rig.plant, deployment.plant).parameters) {
      text += ";" + p.name + "=" + ExactText(p.value);
    }
    rig.plant_parameters = text;
  }
  for (size_t i = 0; i < plant.num_inputs(); ++i) {
    rig.u_min.push_back(plant.input_min(i));
    rig.u_max.push_back(plant.input_max(i));
  }
  return rig;
}

std::string DefaultPluginDir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "lib/rotorlab/plugins";
  return (exe.parent_path().parent_path() / "lib" / "rotorlab" / "plugins").string();
}

PluginLibrary::PluginLibrary(const std::string& source, const std::string& private_dir, const std::string& plugin_name) : source_(source) {
  // dlopen the copy, never the file itself: a rebuilt .so (same path) must load as a new library.
  const std::string copy = private_dir + "/librotorlab_" + plugin_name + "." + std::to_string(++g_copies) + ".so";
  std::error_code ec;
  std::filesystem::copy_file(source, copy, std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) throw std::runtime_error("plugin '" + plugin_name + "': cannot copy " + source + " to " + copy + ": " + ec.message());
  handle_ = dlopen(copy.c_str(), RTLD_NOW | RTLD_LOCAL);
  const std::string dl_error = handle_ == nullptr ? dlerror() : "";
  std::filesystem::remove(copy, ec);  // mapped (or failed): the copy is no longer needed
  if (handle_ == nullptr) throw std::runtime_error("plugin '" + plugin_name + "' (" + source + "): dlopen failed: " + dl_error);
  auto* entry = reinterpret_cast<rl_plugin_entry_fn>(dlsym(handle_, RL_PLUGIN_ENTRY_SYMBOL));
  std::string problem;
  if (entry == nullptr) {
    problem = dlsym(handle_, "rotorlab_plugin_entry_v1") != nullptr
                  ? "exports the ABI 1 entry rotorlab_plugin_entry_v1; rebuild it against this rotorlab (ABI " +
                        std::to_string(RL_PLUGIN_ABI_VERSION) + ")"
                  : std::string("does not export ") + RL_PLUGIN_ENTRY_SYMBOL;
  } else {
    table_ = entry();
    if (table_ == nullptr) problem = "entry returned no table";
    else if (table_->abi_version != RL_PLUGIN_ABI_VERSION)
      problem = "ABI version " + std::to_string(table_->abi_version) + ", this rotorlabd speaks " + std::to_string(RL_PLUGIN_ABI_VERSION);
    else if (table_->struct_size < sizeof(rl_plugin)) problem = "function table is truncated";
    else if (!table_->create || !table_->configure || !table_->activate || !table_->update || !table_->deactivate || !table_->destroy)
      problem = "function table has null entries";
    else if ((table_->prepare_params == nullptr) != (table_->apply_params == nullptr) ||
             (table_->prepare_params == nullptr) != (table_->release_params == nullptr))
      problem = "prepare_params, apply_params and release_params must be all set or all null";
    else if (table_->name == nullptr || table_->version == nullptr) problem = "table has no name or version";
    else if (table_->n_schema > 0 && table_->schema == nullptr) problem = "schema count without a schema";
  }
  if (!problem.empty()) {
    dlclose(handle_);
    handle_ = nullptr;
    throw std::runtime_error("plugin '" + plugin_name + "' (" + source + "): " + problem);
  }
}

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

std::vector<std::string> PluginSearchPath(const config::Deployment& d, const std::string& override_dir) {
  std::vector<std::string> dirs{!override_dir.empty() ? override_dir : !d.executive.plugin_dir.empty() ? d.executive.plugin_dir : DefaultPluginDir()};
  for (const std::string& dir : d.plugins.dirs) {
    if (std::find(dirs.begin(), dirs.end(), dir) == dirs.end()) dirs.push_back(dir);
  }
  return dirs;
}

PluginLoader::PluginLoader(std::vector<std::string> plugin_dirs) : plugin_dirs_(std::move(plugin_dirs)) {
  if (plugin_dirs_.empty()) throw std::runtime_error("no plugin directory");
  std::string templ = "/tmp/rotorlabd-plugins-XXXXXX";
  if (mkdtemp(templ.data()) == nullptr) throw std::runtime_error("cannot create a private plugin directory under /tmp");
  private_dir_ = templ;
}

PluginLoader::~PluginLoader() {
  std::error_code ec;
  std::filesystem::remove_all(private_dir_, ec);
}

std::string PluginLoader::Find(const std::string& plugin_name) const {
  // A plugin is named, never given as a path, so nothing outside the plugin directory loads.
  if (!IsPluginName(plugin_name)) throw std::runtime_error("plugin name '" + plugin_name + "' is not of [a-z0-9_-]");
  const std::string file = "librotorlab_" + plugin_name + ".so";
  std::string searched;
  for (const std::string& dir : plugin_dirs_) {
    const std::string candidate = (std::filesystem::path(dir) / file).string();
    std::error_code ec;
    if (std::filesystem::exists(candidate, ec)) return candidate;
    searched += (searched.empty() ? "" : ", ") + dir;
  }
  throw std::runtime_error("plugin '" + plugin_name + "': no file " + file + " in " + searched);
}

std::shared_ptr<PluginLibrary> PluginLoader::Load(const std::string& plugin_name) {
  const std::string source = Find(plugin_name);
  struct stat st {};
  if (stat(source.c_str(), &st) != 0) throw std::runtime_error("plugin '" + plugin_name + "': " + source + " vanished");
  const int64_t mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
  Entry& entry = cache_[plugin_name];
  if (auto cached = entry.library.lock(); cached && entry.mtime_ns == mtime_ns && entry.size == static_cast<uint64_t>(st.st_size)) {
    return cached;
  }
  auto library = std::make_shared<PluginLibrary>(source, private_dir_, plugin_name);
  entry = {mtime_ns, static_cast<uint64_t>(st.st_size), library};
  return library;
}

ControllerInstance::ControllerInstance(std::shared_ptr<PluginLibrary> library, const RigShape& rig, const config::ControllerConfig& config,
                                       const std::vector<Setting>* params)
    : library_(std::move(library)), table_(&library_->table()), name_(config.name), plugin_(config.plugin),
      params_(params != nullptr ? *params : config.params), rig_(rig) {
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
  const std::vector<Setting> given = WithPlantParameters(params_);
  const std::vector<rl_param> abi = ToAbi(given);
  const rl_status st = table_->configure(instance_, abi.data(), abi.size(), err.data(), err.size());
  if (st != RL_OK) {
    table_->destroy(instance_);
    instance_ = nullptr;
    throw std::runtime_error("controller '" + config.name + "': configure failed: " + err.data());
  }
}

ControllerInstance::~ControllerInstance() {
  if (quarantined()) {
    // Its code may be corrupt and its memory shared with the plugin: leave both alone, and keep
    // the library mapped for the rest of the process (a deliberate leak, one per crash).
    new std::shared_ptr<PluginLibrary>(std::move(library_));  // NOLINT: never freed
    return;
  }
  if (instance_ != nullptr) table_->destroy(instance_);
}

std::string ControllerInstance::Describe(const std::string& what) const {
  if (table_->describe == nullptr) return "";
  const size_t need = table_->describe(instance_, what.c_str(), nullptr, 0);
  if (need == 0) return "";
  std::string out(need, '\0');
  table_->describe(instance_, what.c_str(), out.data(), out.size());
  out.resize(need - 1);
  return out;
}

std::vector<Setting> ControllerInstance::WithPlantParameters(const std::vector<Setting>& params) const {
  const bool declared = std::any_of(table_->schema, table_->schema + table_->n_schema,
                                    [](const rl_param_schema& d) { return std::string(d.key) == plugin::kPlantParametersKey; });
  std::vector<Setting> out = params;
  for (const Setting& s : params) {
    if (s.key == plugin::kPlantParametersKey) {
      throw std::runtime_error("controller '" + name_ + "': '" + plugin::kPlantParametersKey +
                               "' is set by rotorlab from the plant table ([<plant>.nominal], [<plant>.scale], include), not in [controllers." + name_ + ".params]");
    }
  }
  if (declared) out.push_back(Setting{plugin::kPlantParametersKey, rig_.plant_parameters, 0});
  return out;
}

rl_param_block* ControllerInstance::PrepareParams(const std::vector<Setting>& params) {
  if (table_->prepare_params == nullptr) throw std::runtime_error("controller '" + name_ + "' (plugin " + plugin_ + ") does not take live parameters");
  const std::vector<Setting> given = WithPlantParameters(params);
  const std::vector<rl_param> abi = ToAbi(given);
  std::array<char, 512> err{};
  rl_param_block* block = table_->prepare_params(instance_, abi.data(), abi.size(), err.data(), err.size());
  if (block == nullptr) throw std::runtime_error("controller '" + name_ + "': parameters refused: " + err.data());
  return block;
}

}  // namespace rotorlab::host
