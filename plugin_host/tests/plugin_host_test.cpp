// Plugin loading without a rig: name rules, the copy-before-dlopen cache, and every shipped
// plugin's schema against what its configure accepts (a schema that lies is a bug).
#include "rotorlab/host/plugin_host.hpp"
#include "rotorlab/plugin.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <thread>

using rotorlab::Setting;
using rotorlab::host::ControllerInstance;
using rotorlab::host::PluginLoader;
using rotorlab::host::RigShape;

namespace {
RigShape Rig(const std::string& plant, uint32_t n_y, uint32_t n_u, double u_min, double u_max) {
  RigShape rig;
  rig.rig_name = "unit";
  rig.plant = plant;
  rig.n_y = rig.n_r = n_y;
  rig.n_u = n_u;
  rig.u_min.assign(n_u, u_min);
  rig.u_max.assign(n_u, u_max);
  return rig;
}
RigShape Trms() { return Rig("trms", 2, 2, -1, 1); }
rotorlab::config::ControllerConfig Config(const std::string& plugin, std::vector<Setting> params = {}) {
  rotorlab::config::ControllerConfig c;
  c.name = "c";
  c.plugin = plugin;
  c.params = std::move(params);
  return c;
}
}  // namespace

TEST(PluginHost, NamesNeverPaths) {
  PluginLoader loader(ROTORLAB_PLUGIN_DIR);
  for (const std::string bad : {"../etc/passwd", "/tmp/x", "Trms", "", "a b"}) {
    try {
      (void)loader.Load(bad);
      ADD_FAILURE() << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("is not of [a-z0-9_-]"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW((void)loader.Load("not_built"), std::runtime_error);
}

TEST(PluginHost, UnchangedFileReusesItsLibraryARebuiltOneLoadsAgain) {
  namespace fs = std::filesystem;
  char templ[] = "/tmp/rotorlab-plugin-host-XXXXXX";
  const std::string dir = mkdtemp(templ);
  fs::copy_file(std::string(ROTORLAB_PLUGIN_DIR) + "/librotorlab_trms_pid.so", dir + "/librotorlab_trms_pid.so");
  PluginLoader loader(dir);
  const auto a = loader.Load("trms_pid");
  EXPECT_EQ(loader.Load("trms_pid").get(), a.get());
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  fs::copy_file(std::string(ROTORLAB_PLUGIN_DIR) + "/librotorlab_pid_c.so", dir + "/librotorlab_trms_pid.so", fs::copy_options::overwrite_existing);
  const auto b = loader.Load("trms_pid");
  EXPECT_NE(b.get(), a.get());
  EXPECT_STREQ(b->table().name, "pid_c");  // the new file, while `a` (the old one) stays usable
  EXPECT_STREQ(a->table().name, "trms_pid");
  fs::remove_all(dir);
}

// What each array parameter needs to be a good value: its length (and, where one value alone
// means something, a meaningful one). Everything else comes from the schema.
std::vector<double> GoodArray(const std::string& plugin, const rl_param_schema& s) {
  const std::string key = s.key;
  if (plugin == "pid_c") return key == "map" ? std::vector<double>{1, 0} : std::vector<double>{s.min, s.min};  // one per channel
  if (plugin == "lqg") return key == "q" || key == "w" ? std::vector<double>(6, 1.0) : std::vector<double>(2, 1.0);
  if (plugin == "flc_t1" || plugin == "flc_it2") return key == "centers" ? std::vector<double>{-1, -0.5, 0, 0.5, 1} : std::vector<double>(25, 0.0);
  if (plugin == "lmn_hinf") {
    if (key == "operating_points") return {0.0, 5 * std::numbers::pi / 16, 9 * std::numbers::pi / 16};  // the thesis' three points
    if (key == "e_ss") return {0.01, 0.005, 0.1, 0.005, 0.1, 0.005};
    if (key == "omega_b") return {0.051, 0.005, 0.05, 0.008, 0.05, 0.008};
    if (key == "m_p") return {5, 1, 3, 1, 3, 1};
    return {0.1, 2.0, 0.2, 1.0, 0.2, 1.0};  // w_t
  }
  if (plugin == "quad_pid") return key == "integrate_below" ? std::vector<double>(4, 0.3) : std::vector<double>{5, 3, 3, 3};
  ADD_FAILURE() << "no good value known for " << plugin << "." << key;
  return {};
}

// Every shipped plugin, every schema entry: the declared default (or a good array) is accepted,
// a value past the declared range, of the wrong type or not among the choices refused with the
// parameter's name, by configure and by prepare_params alike. The reader takes its ranges from
// the schema (plugin.hpp), so this proves that each declared parameter is read and enforced.
TEST(PluginHost, EveryShippedSchemaIsWhatConfigureAccepts) {
  PluginLoader loader(ROTORLAB_PLUGIN_DIR);
  const RigShape trms = Trms(), ce150 = Rig("ce150", 2, 2, -1, 1), quad = Rig("quadrotor", 6, 4, 0, 1220.5);
  const std::vector<std::pair<std::string, const RigShape*>> shipped{{"trms_pid", &trms}, {"pid_c", &trms}, {"lqg", &trms}, {"flc_t1", &trms},
                                                                     {"flc_it2", &trms}, {"lmn_hinf", &ce150}, {"quad_pid", &quad}};
  for (const auto& [plugin, rig] : shipped) {
    const auto library = loader.Load(plugin);
    const rl_plugin& t = library->table();
    ASSERT_GT(t.n_schema, 0u) << plugin;
    ControllerInstance instance(library, *rig, Config(plugin));
    for (size_t i = 0; i < t.n_schema; ++i) {
      const rl_param_schema& s = t.schema[i];
      const std::string what = plugin + "." + s.key;
      if (std::string(s.key) == rotorlab::plugin::kPlantParametersKey) {
        // Reserved: the host sets it from the plant table, a deployment may not.
        try {
          ControllerInstance refused(library, *rig, Config(plugin, {Setting{s.key, std::string("plant=trms"), 1}}));
          ADD_FAILURE() << what << ": a deployment set the host's plant parameters";
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("is set by rotorlab from the plant table"), std::string::npos) << e.what();
        }
        continue;
      }
      Setting good{s.key, 0.0, 1};
      std::vector<Setting> bads;
      auto bad = [&](decltype(Setting::value) v) { bads.push_back({s.key, std::move(v), 1}); };
      if (s.kind == RL_PARAM_NUMBER) {
        good.value = s.default_number;
        bad(s.max + 1.0 + std::abs(s.max));
        bad(s.min - 1.0 - std::abs(s.min));
        bad(true);
      } else if (s.kind == RL_PARAM_NUMBERS) {
        const std::vector<double> ok = GoodArray(plugin, s);
        good.value = ok;
        std::vector<double> over = ok;
        over.front() = s.max + 1.0 + std::abs(s.max);
        bad(over);
        bad(std::string("1,2"));
      } else if (s.kind == RL_PARAM_BOOL) {
        good.value = s.default_number != 0.0;
        bad(std::string("yes"));
      } else {
        good.value = std::string(s.default_text != nullptr ? s.default_text : "");
        bad(std::string("no-such-choice"));
        bad(1.0);
      }
      EXPECT_NO_THROW(ControllerInstance(library, *rig, Config(plugin, {good}))) << what;
      rl_param_block* block = nullptr;
      EXPECT_NO_THROW(block = instance.PrepareParams({good})) << what;
      if (block != nullptr) instance.ReleaseParams(block);
      for (const auto& b : bads) {
        try {
          ControllerInstance refused(library, *rig, Config(plugin, {b}));
          ADD_FAILURE() << what << ": a bad value was accepted";
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find(s.key), std::string::npos) << what << ": the refusal does not name it: " << e.what();
        }
        EXPECT_THROW((void)instance.PrepareParams({b}), std::runtime_error) << what;
      }
    }
    // An unknown key is refused too.
    EXPECT_THROW(ControllerInstance(library, *rig, Config(plugin, {{"kp_typo", 1.0, 1}})), std::runtime_error) << plugin;
  }
}

// The search path: the first directory that has the file wins; a missing plugin names them all.
TEST(PluginHost, ASearchPathLoadsFromTheFirstDirectoryThatHasThePlugin) {
  namespace fs = std::filesystem;
  char templ[] = "/tmp/rotorlab-plugin-path-XXXXXX";
  const std::string root = mkdtemp(templ), first = root + "/first", second = root + "/second";
  fs::create_directories(first);
  fs::create_directories(second);
  fs::copy_file(std::string(ROTORLAB_PLUGIN_DIR) + "/librotorlab_pid_c.so", second + "/librotorlab_mine.so");
  fs::copy_file(std::string(ROTORLAB_PLUGIN_DIR) + "/librotorlab_trms_pid.so", first + "/librotorlab_both.so");
  fs::copy_file(std::string(ROTORLAB_PLUGIN_DIR) + "/librotorlab_pid_c.so", second + "/librotorlab_both.so");
  PluginLoader loader(std::vector<std::string>{first, second});
  EXPECT_STREQ(loader.Load("mine")->table().name, "pid_c") << "found in the second directory";
  EXPECT_STREQ(loader.Load("both")->table().name, "trms_pid") << "the first directory wins";
  try {
    (void)loader.Load("absent");
    ADD_FAILURE() << "loaded a plugin that is nowhere";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no file librotorlab_absent.so in " + first + ", " + second), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}

TEST(PluginHost, TheSearchPathIsTheOverrideOrTheExecutivesDirectoryThenTheUsers) {
  rotorlab::config::Deployment d;
  d.plugins.dirs = {"/var/lib/rotorlab/plugins", "/opt/lab"};
  EXPECT_EQ(rotorlab::host::PluginSearchPath(d).front(), rotorlab::host::DefaultPluginDir());
  d.executive.plugin_dir = "/opt/lab";
  EXPECT_EQ(rotorlab::host::PluginSearchPath(d), (std::vector<std::string>{"/opt/lab", "/var/lib/rotorlab/plugins"})) << "duplicates dropped";
  EXPECT_EQ(rotorlab::host::PluginSearchPath(d, "/tmp/p"), (std::vector<std::string>{"/tmp/p", "/var/lib/rotorlab/plugins", "/opt/lab"}));
}
