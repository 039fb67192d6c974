#include "rotorlab/config/deployment.hpp"

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "section.hpp"

namespace rotorlab::config {
namespace {

using detail::Section;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Fnv1a64Hex(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, h);
  return buf;
}

// Number of outputs per plant, for checking the reference's length.
size_t PlantOutputs(const std::string& plant) { return plant == "trms" ? 2 : 0; }
size_t PlantStates(const std::string& plant) { return plant == "trms" ? 6 : 0; }

ControllerConfig ReadController(Section& controllers, const std::string& name) {
  Section s = controllers.Table(name);
  if (!s.present()) s.Fail(name, "expected a table");
  ControllerConfig c;
  c.name = name;
  c.line = s.line();
  c.plugin = s.Identifier("plugin", std::nullopt);
  Section params = s.Table("params");
  for (const std::string& key : params.Keys()) {
    const toml::node* node = params.Raw(key);
    Param p;
    p.key = key;
    p.line = static_cast<int>(node->source().begin.line);
    if (node->is_floating_point()) p.value = *node->value<double>();
    else if (node->is_integer()) p.value = static_cast<double>(*node->value<int64_t>());
    else if (node->is_boolean()) p.value = *node->value<bool>();
    else if (node->is_string()) p.value = *node->value<std::string>();
    else if (node->is_array()) p.value = params.Numbers(key, std::nullopt, 1, 256);
    else params.FailAt(*node, key, "expected a number, boolean, string or array of numbers, got " + detail::Describe(*node));
    c.params.push_back(std::move(p));
  }
  params.Finish();
  s.Finish();
  return c;
}

}  // namespace

const ControllerConfig* Deployment::FindController(const std::string& name) const noexcept {
  for (const auto& c : controllers) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

Deployment ParseDeployment(const std::string& text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(source_name, static_cast<int>(e.source().begin.line), "", std::string("TOML syntax error: ") + std::string(e.description()));
  }
  Deployment d;
  d.path = source_name;
  d.hash = Fnv1a64Hex(text);
  Section top(&root, "", &d.path, 1);

  Section rig = top.Table("rig");
  if (!rig.present()) top.Fail("rig", "missing table [rig]");
  d.rig.name = rig.Identifier("name", std::nullopt);
  d.rig.plant = rig.String("plant", "trms", {"trms"});
  const size_t n_out = PlantOutputs(d.rig.plant);
  d.rig.reference = rig.Numbers("reference", std::vector<double>(n_out, 0.0), n_out, n_out);
  d.rig.controller = rig.Identifier("controller", std::nullopt);
  rig.Finish();

  Section exec = top.Table("executive");
  d.executive.rate_hz = exec.Number("rate_hz", 1000.0, 1.0, 20000.0, "Hz");
  d.executive.timing = exec.String("timing", "timer", {"timer"});
  d.executive.plugin_dir = exec.String("plugin_dir", "");
  d.executive.sensor_timeout_ms = exec.Number("sensor_timeout_ms", 50.0, 0.1, 10000.0, "ms");
  exec.Finish();

  Section rt = top.Table("rt");
  d.rt.priority = rt.Integer("priority", 80, 0, 99);
  d.rt.cpu = rt.Integer("cpu", -1, -1, 1023);
  d.rt.lock_memory = rt.Bool("lock_memory", true);
  d.rt.allow_non_rt = rt.Bool("allow_non_rt", false);
  rt.Finish();

  Section sim = top.Table("sim");
  d.sim.rate_hz = sim.Number("rate_hz", 1000.0, 1.0, 20000.0, "Hz");
  d.sim.step_s = sim.Number("step_s", 0.001, 1e-6, 0.1, "s");
  const size_t n_x = PlantStates(d.rig.plant);
  d.sim.initial_state = sim.Numbers("initial_state", std::vector<double>{}, n_x, n_x);
  d.sim.command_timeout_ms = sim.Number("command_timeout_ms", 100.0, 1.0, 60000.0, "ms");
  if (d.sim.step_s > 1.0 / d.sim.rate_hz + 1e-12) {
    sim.Fail("step_s", "expected a step no longer than the sample period 1/rate_hz = " + std::to_string(1.0 / d.sim.rate_hz) + " s");
  }
  sim.Finish();

  Section trms = top.Table("trms");
  d.trms.clamp_speeds = trms.Bool("clamp_speeds", true);
  d.trms.printed_main_polynomial = trms.Bool("printed_main_polynomial", false);
  d.trms.input_limit = trms.Number("input_limit", 1.0, 0.01, 1.0, "drive units");
  trms.Finish();

  Section tel = top.Table("telemetry");
  d.telemetry.state_decimation = tel.Integer("state_decimation", 10, 1, 100000);
  d.telemetry.status_period_ms = tel.Number("status_period_ms", 500.0, 10.0, 60000.0, "ms");
  tel.Finish();

  Section dds = top.Table("dds");
  d.dds.domain = dds.Integer("domain", 0, 0, 230);
  d.dds.loopback = dds.Bool("loopback", true);
  dds.Finish();

  Section controllers = top.Table("controllers");
  if (!controllers.present()) top.Fail("controllers", "missing: at least one [controllers.NAME] table");
  for (const std::string& name : controllers.Keys()) d.controllers.push_back(ReadController(controllers, name));
  controllers.Finish();
  if (d.FindController(d.rig.controller) == nullptr) {
    std::string known;
    for (const auto& c : d.controllers) known += (known.empty() ? "" : ", ") + c.name;
    const toml::node* node = root["rig"]["controller"].node();
    throw ConfigError(d.path, node != nullptr ? static_cast<int>(node->source().begin.line) : 1, "rig.controller",
                      "expected the name of a [controllers.NAME] table (" + known + "), got \"" + d.rig.controller + "\"");
  }
  top.Finish();
  return d;
}

Deployment LoadDeployment(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseDeployment(text.str(), path);
}

}  // namespace rotorlab::config
