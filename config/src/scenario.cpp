#include "rotorlab/config/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "excitation_tables.hpp"
#include "includes.hpp"
#include "section.hpp"

namespace rotorlab::config {
namespace {

using detail::NumberArray;
using detail::NumberOr;
using detail::ParseToml;
using detail::ReadText;
using detail::Section;
using detail::SubArray;
using detail::SubTable;

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& source_name) {
  const toml::table root = ParseToml(text, source_name);
  Scenario s;
  s.path = source_name;
  s.text = text;
  Section top(&root, "", &s.path, 1);

  Section exp = top.Table("experiment");
  if (!exp.present()) top.Fail("experiment", "missing table [experiment]");
  s.title = exp.String("title", std::filesystem::path(source_name).stem().string());
  const std::string config = exp.String("config", std::nullopt);
  const std::filesystem::path cfg(config);
  s.config_path = cfg.is_absolute() ? cfg.string() : (std::filesystem::path(source_name).parent_path() / cfg).lexically_normal().string();
  s.controller = exp.String("controller", "");
  s.duration_s = exp.Number("duration_s", std::nullopt, 1e-3, 1e6, "s");
  s.seed = static_cast<uint64_t>(exp.Integer("seed", 1, 0, std::numeric_limits<int>::max()));
  s.initial_state = exp.Numbers("initial_state", std::vector<double>{}, 1, 16);
  exp.Finish();

  for (Section& t : top.TableArray("reference")) {
    ScenarioReference r;
    r.line = t.line();
    r.t_s = t.Number("t", std::nullopt, 0.0, s.duration_s, "s");
    r.value = t.Numbers("value", std::nullopt, 1, 16);
    r.ramp_s = t.Number("ramp_s", 0.0, 0.0, 1e6, "s");
    t.Finish();
    s.references.push_back(r);
  }
  // By time, equal times in file order (not std::stable_sort: see control/src/fuzzy.cpp).
  std::sort(s.references.begin(), s.references.end(), [](const auto& a, const auto& b) { return a.t_s != b.t_s ? a.t_s < b.t_s : a.line < b.line; });

  Section noise = top.Table("noise");
  if (noise.present()) {
    s.noise_line = noise.line();
    s.noise_sigma = noise.Numbers("sigma", std::nullopt, 1, 16);
    s.noise_quantum = noise.Numbers("quantum", std::vector<double>{}, 1, 16);
    for (double v : s.noise_quantum) {
      if (v < 0) noise.Fail("quantum", "expected resolutions >= 0 [output units] (0: none)");
    }
    for (double v : s.noise_sigma) {
      if (v < 0) noise.Fail("sigma", "expected standard deviations >= 0 [output units]");
    }
  }
  noise.Finish();

  // [plant.scale] and [controller.params] are checked for their shape here; their keys are the
  // plant's and the plugin's to judge, when the derived deployment is loaded.
  Section plant = top.Table("plant");
  Section scale = plant.Table("scale");
  for (const Setting& f : scale.Settings()) {
    const double* factor = std::get_if<double>(&f.value);
    if (factor == nullptr || !(*factor > 0.0)) {
      throw ConfigError(s.path, f.line, "plant.scale." + f.key, "expected a factor > 0");
    }
  }
  Section nominal = plant.Table("nominal");
  for (const Setting& f : nominal.Settings()) {
    const double* value = std::get_if<double>(&f.value);
    if (value == nullptr || !std::isfinite(*value)) throw ConfigError(s.path, f.line, "plant.nominal." + f.key, "expected a number");
  }
  (void)plant.Table("options").Settings();  // any plant option (the plant judges them)
  plant.Finish();
  Section controller = top.Table("controller");
  Section params = controller.Table("params");
  (void)params.Settings();
  controller.Finish();

  for (Section& t : top.TableArray("disturbance")) {
    ScenarioDisturbance d;
    d.line = t.line();
    d.t_s = t.Number("t", std::nullopt, 0.0, 1e9, "s");
    d.duration_s = t.Number("duration_s", 0.0, 0.0, 1e9, "s");
    d.channel = t.String("channel", std::nullopt);
    d.value = t.Number("value", std::nullopt, -1e9, 1e9, "unit of the channel");
    t.Finish();
    s.disturbances.push_back(d);
  }
  for (Section& t : top.TableArray("swap")) {
    ScenarioSwap w;
    w.line = t.line();
    w.t_s = t.Number("t", std::nullopt, 0.0, s.duration_s, "s");
    w.controller = t.Identifier("controller", std::nullopt);
    w.line = static_cast<int>(t.Raw("controller")->source().begin.line);  // errors point at the name
    t.Finish();
    s.swaps.push_back(w);
  }
  s.excitation = detail::ReadExcitationEntries(top);
  top.Finish();
  return s;
}

Scenario LoadScenario(const std::string& path) { return ParseScenario(ReadText(path), path); }

std::string ExperimentDeployment(const Scenario& s, std::span<const std::string_view> outputs, const std::string& rig_name) {
  toml::table d = ParseToml(ReadText(s.config_path), s.config_path);
  (void)detail::MergeIncludes(d, s.config_path);  // the derived deployment lives elsewhere: it carries their values
  const toml::table scenario = ParseToml(s.text, s.path);
  const std::string& file = s.config_path;

  toml::table& rig = SubTable(d, "rig", file, "rig");
  rig.insert_or_assign("name", rig_name);
  const std::string controller = s.controller.empty() ? rig["controller"].value_or(std::string{}) : s.controller;
  toml::table& controllers = SubTable(d, "controllers", file, "controllers");
  auto require_controller = [&](const std::string& name, int line, const std::string& key) {
    if (controllers.get_as<toml::table>(name) == nullptr) {
      std::string known;
      for (const auto& [k, v] : controllers) known += (known.empty() ? "" : ", ") + std::string(k.str());
      throw ConfigError(s.path, line, key, "expected a controller of " + s.config_path + " (" + known + "), got \"" + name + "\"");
    }
  };
  require_controller(controller, 1, "experiment.controller");
  rig.insert_or_assign("controller", controller);

  // Lockstep on the simulator's clock, one sample per cycle, every cycle in the telemetry.
  toml::table& exec = SubTable(d, "executive", file, "executive");
  exec.insert_or_assign("timing", "lockstep");
  const double rate_hz = NumberOr(exec.get("rate_hz"), 1000.0);
  toml::table& sim = SubTable(d, "sim", file, "sim");
  sim.insert_or_assign("mode", "lockstep");
  sim.insert_or_assign("rate_hz", rate_hz);
  sim.insert_or_assign("seed", static_cast<int64_t>(s.seed));
  if (!s.initial_state.empty()) sim.insert_or_assign("initial_state", NumberArray(s.initial_state));
  toml::table& tel = SubTable(d, "telemetry", file, "telemetry");
  tel.insert_or_assign("publish_state", true);
  tel.insert_or_assign("state_decimation", 1);
  tel.insert_or_assign("lossless", true);
  // Simulated time needs no real-time scheduling, and must not take it: at the rig's SCHED_FIFO
  // priority on its CPU, an experiment would compete with a live rig on the same PC, and experiments
  // side by side starve every ordinary thread (RouDi's and each process's keep-alive among them).
  toml::table& rt = SubTable(d, "rt", file, "rt");
  rt.insert_or_assign("priority", 0);
  rt.insert_or_assign("cpu", -1);
  rt.insert_or_assign("allow_non_rt", true);

  if (!s.noise_sigma.empty()) {
    if (s.noise_sigma.size() != outputs.size()) {
      throw ConfigError(s.path, s.noise_line, "noise.sigma", "expected " + std::to_string(outputs.size()) + " values, one per output");
    }
    if (!s.noise_quantum.empty() && s.noise_quantum.size() != outputs.size()) {
      throw ConfigError(s.path, s.noise_line, "noise.quantum", "expected " + std::to_string(outputs.size()) + " values, one per output");
    }
    toml::table& sensors = SubTable(sim, "sensors", file, "sim.sensors");
    for (size_t i = 0; i < outputs.size(); ++i) {
      const std::string name(outputs[i]);
      toml::table& sensor = SubTable(sensors, name, file, "sim.sensors." + name);
      sensor.insert_or_assign("noise_std", s.noise_sigma[i]);
      if (!s.noise_quantum.empty()) sensor.insert_or_assign("quantum", s.noise_quantum[i]);
    }
  }
  if (!s.disturbances.empty()) {
    toml::array& disturbances = SubArray(sim, "disturbances", file, "sim.disturbances");
    for (const auto& dist : s.disturbances) {
      disturbances.push_back(toml::table{{"input", dist.channel}, {"start_s", dist.t_s}, {"duration_s", dist.duration_s}, {"value", dist.value}});
    }
  }

  const std::string plant = rig["plant"].value_or(std::string("trms"));
  // [plant.scale] and [plant.nominal] are the simulated rig's truth, not the model the daemon and
  // the controllers are given: they go to [sim.truth.*], which only rotorlab-sim reads.
  if (const toml::table* factors = scenario["plant"]["scale"].as_table()) {
    toml::table& scale = SubTable(SubTable(sim, "truth", file, "sim.truth"), "scale", file, "sim.truth.scale");
    for (const auto& [key, node] : *factors) {
      const double existing = NumberOr(scale.get(key.str()), 1.0);
      scale.insert_or_assign(key.str(), existing * NumberOr(&node, 1.0));
    }
  }
  // [plant.nominal] replaces values, so that a scenario can run what no factor reaches: 0, e.g. the
  // quadrotor's ideal motors. [plant.options] replaces the deployment's plant options (model,
  // inertia_mode, ...), for the daemon and the simulator alike.
  if (const toml::table* options = scenario["plant"]["options"].as_table()) {
    toml::table& plant_table = SubTable(d, plant, file, plant);
    for (const auto& [key, node] : *options) plant_table.insert_or_assign(key.str(), node);
  }
  if (const toml::table* values = scenario["plant"]["nominal"].as_table()) {
    toml::table& nominal_table = SubTable(SubTable(sim, "truth", file, "sim.truth"), "nominal", file, "sim.truth.nominal");
    for (const auto& [key, node] : *values) nominal_table.insert_or_assign(key.str(), NumberOr(&node, 0.0));
  }
  if (const toml::table* overrides = scenario["controller"]["params"].as_table()) {
    toml::table& params = SubTable(SubTable(controllers, controller, file, "controllers." + controller), "params", file,
                                   "controllers." + controller + ".params");
    for (const auto& [key, node] : *overrides) params.insert_or_assign(key.str(), node);
  }

  toml::array& schedule = SubArray(d, "schedule", file, "schedule");
  for (const auto& r : s.references) {
    if (r.value.size() != outputs.size()) {
      throw ConfigError(s.path, r.line, "reference.value", "expected " + std::to_string(outputs.size()) + " values, one per output");
    }
    if (r.t_s == 0.0 && r.ramp_s == 0.0) rig.insert_or_assign("reference", NumberArray(r.value));
    schedule.push_back(toml::table{{"t_s", r.t_s}, {"reference", NumberArray(r.value)}, {"ramp_s", r.ramp_s}});
  }
  for (const auto& w : s.swaps) {
    require_controller(w.controller, w.line, "swap.controller");
    schedule.push_back(toml::table{{"t_s", w.t_s}, {"swap", w.controller}});
  }
  if (schedule.empty()) d.erase("schedule");
  if (!s.excitation.empty()) {
    detail::CheckExcitationAtRate(s.excitation, rate_hz, s.path);  // named by the scenario's lines
    toml::array& excitation = SubArray(d, "excitation", file, "excitation");
    for (const auto& e : s.excitation) excitation.push_back(detail::ExcitationTable(e));
  }

  std::ostringstream out;
  out << "# Derived by `rotorlab experiment " << s.path << "` from " << s.config_path << " (docs/experiments.md).\n"
      << toml::toml_formatter(d) << "\n";
  return out.str();
}

}  // namespace rotorlab::config
