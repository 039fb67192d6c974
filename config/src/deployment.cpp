#include "rotorlab/config/deployment.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "excitation_tables.hpp"
#include "includes.hpp"
#include "section.hpp"

namespace rotorlab::config {

const char* TimingName(Timing t) noexcept {
  switch (t) {
    case Timing::kTimer: return "timer";
    case Timing::kSensor: return "sensor";
    case Timing::kLockstep: return "lockstep";
  }
  return "timer";
}

const char* SimModeName(SimMode m) noexcept { return m == SimMode::kLockstep ? "lockstep" : "realtime"; }
namespace {

using detail::Section;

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

const std::vector<std::string> kPlants{"trms", "ce150", "quadrotor"};

int LineOr(int line, int fallback) { return line > 0 ? line : fallback; }

void ReadSim(Section& top, Deployment& d) {
  Section sim = top.Table("sim");
  d.sim.line = sim.line();
  d.sim.mode = sim.String("mode", "realtime", {"realtime", "lockstep"}) == "lockstep" ? SimMode::kLockstep : SimMode::kRealtime;
  d.sim.rate_hz = sim.Number("rate_hz", 1000.0, 1.0, 20000.0, "Hz");
  d.sim.step_s = sim.Number("step_s", 0.001, 1e-6, 0.1, "s");
  if (sim.has("initial_state")) d.sim.initial_state_line = static_cast<int>(sim.Raw("initial_state")->source().begin.line);
  d.sim.initial_state = sim.Numbers("initial_state", std::vector<double>{}, 1, 16);
  d.sim.command_timeout_ms = sim.Number("command_timeout_ms", 100.0, 1.0, 60000.0, "ms");
  d.sim.seed = static_cast<uint64_t>(sim.Integer("seed", 1, 0, std::numeric_limits<int>::max()));
  d.sim.actuator_delay_ms = sim.Number("actuator_delay_ms", 0.0, 0.0, 1000.0, "ms");
  if (d.sim.step_s > 1.0 / d.sim.rate_hz + 1e-12) {
    sim.Fail("step_s", "expected a step no longer than the sample period 1/rate_hz = " + std::to_string(1.0 / d.sim.rate_hz) + " s");
  }
  Section sensors = sim.Table("sensors");
  for (const std::string& name : sensors.Keys()) {
    Section c = sensors.Table(name);
    if (!c.present()) sensors.Fail(name, "expected a table [sim.sensors." + name + "]");
    SensorChannelConfig ch;
    ch.name = name;
    ch.line = c.line();
    ch.noise_std = c.Number("noise_std", 0.0, 0.0, 1e6, "output unit");
    ch.quantum = c.Number("quantum", 0.0, 0.0, 1e6, "output unit");
    ch.rate_hz = c.Number("rate_hz", 0.0, 0.0, d.sim.rate_hz, "Hz");
    ch.delay_ms = c.Number("delay_ms", 0.0, 0.0, 1000.0, "ms");
    c.Finish();
    d.sim.sensors.push_back(ch);
  }
  sensors.Finish();
  for (Section& t : sim.TableArray("disturbances")) {
    DisturbanceConfig dist;
    dist.line = t.line();
    dist.input = t.String("input", std::nullopt);
    dist.start_s = t.Number("start_s", std::nullopt, 0.0, 1e9, "s");
    dist.duration_s = t.Number("duration_s", 0.0, 0.0, 1e9, "s");
    dist.value = t.Number("value", std::nullopt, -1e9, 1e9, "unit of the input");
    t.Finish();
    d.sim.disturbances.push_back(dist);
  }
  for (Section& t : sim.TableArray("faults")) {
    SensorFaultConfig f;
    f.line = t.line();
    f.kind = t.String("kind", std::nullopt, {"off", "stuck", "nan", "out_of_range", "delayed", "intermittent"});
    const bool needs_channel = f.kind != "intermittent" && f.kind != "off";
    f.channel = t.String("channel", needs_channel ? std::nullopt : std::optional<std::string>(""));
    f.start_s = t.Number("start_s", 0.0, 0.0, 1e9, "s");
    f.duration_s = t.Number("duration_s", 0.0, 0.0, 1e9, "s");
    f.value = t.Number("value", f.kind == "out_of_range" ? std::nullopt : std::optional<double>(0.0), -1e12, 1e12, "output unit");
    f.delay_ms = t.Number("delay_ms", f.kind == "delayed" ? std::nullopt : std::optional<double>(0.0), 0.0, 1000.0, "ms");
    f.probability = t.Number("probability", 0.5, 0.0, 1.0, "");
    t.Finish();
    d.sim.faults.push_back(f);
  }
  Section truth = sim.Table("truth");
  Section truth_nominal = truth.Table("nominal");
  Section truth_scale = truth.Table("scale");
  d.sim.truth_nominal = truth_nominal.Settings();
  d.sim.truth_scale = truth_scale.Settings();
  truth_nominal.Finish();
  truth_scale.Finish();
  truth.Finish();
  sim.Finish();
}

void ReadPlant(Section& top, Deployment& d) {
  d.plant.table = d.rig.plant;
  Section plant = top.Table(d.rig.plant);
  Section nominal = plant.Table("nominal");
  Section scale = plant.Table("scale");
  d.plant.nominal = nominal.Settings();
  d.plant.scale = scale.Settings();
  d.plant.options = plant.Settings({"nominal", "scale"});
}

ControllerConfig ReadController(Section& controllers, const std::string& name) {
  Section s = controllers.Table(name);
  if (!s.present()) s.Fail(name, "expected a table");
  ControllerConfig c;
  c.name = name;
  c.line = s.line();
  c.plugin = s.Identifier("plugin", std::nullopt);
  Section params = s.Table("params");
  c.params = params.Settings();
  params.Finish();
  s.Finish();
  return c;
}

void ReadComedi(Section& top, Deployment& d) {
  Section c = top.Table("comedi");
  if (!c.present()) return;
  d.comedi.present = true;
  d.comedi.line = c.line();
  d.comedi.device = c.String("device", "/dev/comedi0");
  d.comedi.rate_hz = c.Number("rate_hz", 1000.0, 1.0, 20000.0, "Hz");
  d.comedi.command_timeout_ms = c.Number("command_timeout_ms", 100.0, 1.0, 60000.0, "ms");
  auto channel = [](Section& t, bool input) {
    ComediChannelConfig ch;
    ch.line = t.line();
    ch.name = t.String("name", std::nullopt);
    ch.kind = input ? t.String("kind", "analog", {"analog", "encoder"}) : "analog";
    ch.subdevice = t.Integer("subdevice", std::nullopt, 0, 255);
    ch.channel = t.Integer("channel", std::nullopt, 0, 1023);
    ch.range = t.Integer("range", 0, 0, 255);
    ch.aref = t.String("aref", "ground", {"ground", "common", "diff", "other"});
    ch.scale = t.Number("scale", 1.0, -1e9, 1e9, "");
    ch.offset = t.Number("offset", 0.0, -1e9, 1e9, "");
    if (!input) {
      ch.volts_min = t.Number("volts_min", -10.0, -1e3, 1e3, "V");
      ch.volts_max = t.Number("volts_max", 10.0, -1e3, 1e3, "V");
      if (ch.volts_min >= ch.volts_max) t.Fail("volts_max", "expected volts_min < volts_max");
    }
    t.Finish();
    return ch;
  };
  for (Section& t : c.TableArray("inputs")) d.comedi.inputs.push_back(channel(t, true));
  for (Section& t : c.TableArray("outputs")) d.comedi.outputs.push_back(channel(t, false));
  c.Finish();
}

void ReadExcitation(Section& top, Deployment& d) {
  d.excitation = detail::ReadExcitationEntries(top);
  detail::CheckExcitationAtRate(d.excitation, d.executive.rate_hz, d.path);
}

void ReadSchedule(Section& top, Deployment& d) {
  for (Section& t : top.TableArray("schedule")) {
    ScheduledAction a;
    a.line = t.line();
    a.t_s = t.Number("t_s", std::nullopt, 0.0, 1e9, "s");
    const bool reference = t.has("reference"), swap = t.has("swap");
    if (reference == swap) t.Fail(reference ? "swap" : "reference", "expected exactly one of reference = [...] or swap = \"NAME\" per [[schedule]] entry");
    if (reference) {
      a.kind = ScheduledAction::Kind::kReference;
      a.reference = t.Numbers("reference", std::nullopt, 1, 16);
      a.ramp_s = t.Number("ramp_s", 0.0, 0.0, 1e6, "s");
    } else {
      a.kind = ScheduledAction::Kind::kSwap;
      a.controller = t.Identifier("swap", std::nullopt);
      if (d.FindController(a.controller) == nullptr) t.Fail("swap", "expected the name of a [controllers.NAME] table, got \"" + a.controller + "\"");
    }
    t.Finish();
    d.schedule.push_back(a);
  }
  // By time, entries of the same time in file order (not std::stable_sort: see control/src/fuzzy.cpp).
  std::sort(d.schedule.begin(), d.schedule.end(), [](const ScheduledAction& a, const ScheduledAction& b) { return a.t_s != b.t_s ? a.t_s < b.t_s : a.line < b.line; });
  // Each swap must change the controller: follow the active one through the schedule.
  std::string active = d.rig.controller;
  for (const auto& a : d.schedule) {
    if (a.kind != ScheduledAction::Kind::kSwap) continue;
    if (a.controller == active) {
      throw ConfigError(d.path, a.line, "schedule.swap", "'" + a.controller + "' is already active at t_s = " + std::to_string(a.t_s) + " s");
    }
    active = a.controller;
  }
}

}  // namespace

const ControllerConfig* Deployment::FindController(const std::string& name) const noexcept {
  for (const auto& c : controllers) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

Deployment ParseDeployment(const std::string& text, const std::string& source_name) {
  toml::table root = detail::ParseToml(text, source_name);
  Deployment d;
  d.path = source_name;
  // The included files' bytes are part of what runs: they count in the hash.
  d.hash = Fnv1a64Hex(text + detail::MergeIncludes(root, source_name));
  Section top(&root, "", &d.path, 1);

  Section rig = top.Table("rig");
  if (!rig.present()) top.Fail("rig", "missing table [rig]");
  d.rig.name = rig.Identifier("name", std::nullopt);
  d.rig.line = rig.line();
  d.rig.plant = rig.String("plant", "trms", kPlants);
  if (rig.has("reference")) d.rig.reference_line = static_cast<int>(rig.Raw("reference")->source().begin.line);
  d.rig.reference = rig.Numbers("reference", std::vector<double>{}, 1, 16);
  d.rig.controller = rig.Identifier("controller", std::nullopt);
  d.rig.output_min = rig.Numbers("output_min", std::vector<double>{}, 1, 16);
  d.rig.output_max = rig.Numbers("output_max", std::vector<double>{}, 1, 16);
  d.rig.output_rate_max = rig.Numbers("output_rate_max", std::vector<double>{}, 1, 16);
  d.rig.rate_window_ms = rig.Number("rate_window_ms", 20.0, 0.1, 1000.0, "ms");
  rig.Finish();

  Section exec = top.Table("executive");
  d.executive.rate_hz = exec.Number("rate_hz", 1000.0, 1.0, 20000.0, "Hz");
  const std::string timing = exec.String("timing", "timer", {"timer", "sensor", "lockstep"});
  d.executive.timing = timing == "lockstep" ? Timing::kLockstep : timing == "sensor" ? Timing::kSensor : Timing::kTimer;
  d.executive.plugin_dir = exec.String("plugin_dir", "");
  d.executive.sensor_timeout_ms = exec.Number("sensor_timeout_ms", 50.0, 0.1, 10000.0, "ms");
  d.executive.controller_budget_us = exec.Number("controller_budget_us", 1e6 / d.executive.rate_hz, 1.0, 1e6, "us");
  d.executive.rollback_window_ms = exec.Number("rollback_window_ms", 2000.0, 0.0, 600000.0, "ms");
  exec.Finish();

  Section plugins = top.Table("plugins");
  d.plugins.line = plugins.line();
  d.plugins.dirs = plugins.Strings("dirs", std::vector<std::string>{kUserPluginDir}, 16);
  plugins.Finish();

  Section swap = top.Table("swap");
  d.swap.line = swap.line();
  d.swap.preflight = swap.Bool("preflight", true);
  d.swap.preflight_s = swap.Number("preflight_s", 5.0, 0.1, 600.0, "s");
  swap.Finish();

  Section safety = top.Table("safety");
  d.safety.line = safety.line();
  d.safety.stale_fault_ms = safety.Number("stale_fault_ms", std::max(250.0, d.executive.sensor_timeout_ms), d.executive.sensor_timeout_ms, 600000.0, "ms");
  d.safety.budget_strikes = safety.Integer("budget_strikes", 3, 1, 100000);
  d.safety.hang_ms = safety.Number("hang_ms", 100.0, 1.0, 60000.0, "ms");
  safety.Finish();

  Section commands = top.Table("commands");
  d.commands.max_age_s = commands.Number("max_age_s", 10.0, 0.1, 3600.0, "s");
  d.commands.dds = commands.Bool("dds", true);
  d.commands.local_socket = commands.String("local_socket", "");
  commands.Finish();

  Section rt = top.Table("rt");
  d.rt.priority = rt.Integer("priority", 80, 0, 99);
  d.rt.cpu = rt.Integer("cpu", -1, -1, 1023);
  d.rt.lock_memory = rt.Bool("lock_memory", true);
  d.rt.prefault_heap_kib = static_cast<size_t>(rt.Integer("prefault_heap_kib", 4096, 0, 1 << 20));
  d.rt.allow_non_rt = rt.Bool("allow_non_rt", false);
  rt.Finish();

  ReadSim(top, d);
  ReadPlant(top, d);
  if ((d.executive.timing == Timing::kLockstep) != (d.sim.mode == SimMode::kLockstep)) {
    throw ConfigError(d.path, LineOr(d.sim.line, 1), "sim.mode",
                      "expected executive.timing = \"lockstep\" and sim.mode = \"lockstep\" together (got \"" + std::string(TimingName(d.executive.timing)) +
                          "\" and \"" + SimModeName(d.sim.mode) + "\")");
  }
  if (d.sim.mode == SimMode::kLockstep && std::abs(d.sim.rate_hz - d.executive.rate_hz) > 1e-9) {
    throw ConfigError(d.path, LineOr(d.sim.line, 1), "sim.rate_hz", "expected the executive's rate_hz in lockstep (one sample per cycle)");
  }

  Section tel = top.Table("telemetry");
  d.telemetry.publish_state = tel.Bool("publish_state", true);
  d.telemetry.state_decimation = tel.Integer("state_decimation", 10, 1, 100000);
  d.telemetry.status_period_ms = tel.Number("status_period_ms", 500.0, 10.0, 500.0, "ms");
  d.telemetry.lossless = tel.Bool("lossless", false);
  tel.Finish();

  ReadComedi(top, d);

  Section log = top.Table("log");
  d.log.level = log.String("level", "info", {"trace", "debug", "info", "warn", "error"});
  d.log.target = log.String("target", "stderr", {"stderr", "journald"});
  d.log.audit = log.String("audit", "");
  log.Finish();

  Section dds = top.Table("dds");
  d.dds.domain = dds.Integer("domain", 0, 0, 230);
  d.dds.loopback = dds.Bool("loopback", true);
  d.dds.identity = dds.String("identity", "");
  // A relative identity is relative to the deployment file (under systemd the daemon's working
  // directory is /); trailing slashes are dropped, as the CAs are found in its parent.
  while (d.dds.identity.size() > 1 && d.dds.identity.back() == '/') d.dds.identity.pop_back();
  if (!d.dds.identity.empty() && d.dds.identity.front() != '/') {
    const auto slash = d.path.find_last_of('/');
    if (slash != std::string::npos) d.dds.identity = d.path.substr(0, slash + 1) + d.dds.identity;
  }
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
  ReadSchedule(top, d);
  ReadExcitation(top, d);
  top.Finish();
  return d;
}

namespace {
std::string Number(double v) {
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

std::pair<double, double> EnvelopeOf(const RigConfig& rig, size_t i) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  return {i < rig.output_min.size() ? rig.output_min[i] : -kInf, i < rig.output_max.size() ? rig.output_max[i] : kInf};
}

std::optional<std::string> OutsideEnvelope(const RigConfig& rig, std::span<const double> reference) {
  for (size_t i = 0; i < reference.size(); ++i) {
    const auto [lo, hi] = EnvelopeOf(rig, i);
    if (!(reference[i] >= lo && reference[i] <= hi)) {
      // Appends, not a chain of operator+: GCC 12 at -O3 flags `"..." + std::string&&` (-Wrestrict).
      std::string why = "reference ";
      why.append(std::to_string(i)).append(" = ").append(Number(reference[i])).append(" is outside the rig's envelope [");
      why.append(Number(lo)).append(", ").append(Number(hi)).append("]");
      if (rig.envelope_from_stops) why.append(" (its mechanical stops less a margin)");
      return why;
    }
  }
  return std::nullopt;
}

namespace {
// "; rate az[rad] <= 15/s, el[rad] <= 6/s over 20 ms (the plant's speed bounds)", or "" without one.
std::string RateText(const RigConfig& rig, std::span<const std::string> output_labels) {
  std::string out;
  for (size_t i = 0; i < output_labels.size() && i < rig.output_rate_max.size(); ++i) {
    if (std::isinf(rig.output_rate_max[i])) continue;
    out.append(out.empty() ? "; rate " : ", ").append(output_labels[i]).append(" <= ").append(Number(rig.output_rate_max[i])).append("/s");
  }
  if (out.empty()) return out;
  out.append(" over ").append(Number(rig.rate_window_ms)).append(" ms");
  return out + (rig.rate_from_model ? " (the plant's speed bounds)" : " (the deployment's)");
}
}  // namespace

std::string EnvelopeText(const RigConfig& rig, std::span<const std::string> output_labels) {
  if (rig.output_min.empty() && rig.output_max.empty()) return "none" + RateText(rig, output_labels);
  std::string out;
  for (size_t i = 0; i < output_labels.size(); ++i) {
    const auto [lo, hi] = EnvelopeOf(rig, i);
    if (!out.empty()) out.append(", ");
    out.append(output_labels[i]).append(" ");
    if (std::isinf(lo) && std::isinf(hi)) {
      out.append("unbounded");
    } else {
      out.append("[").append(Number(lo)).append(", ").append(Number(hi)).append("]");
    }
  }
  return out + (rig.envelope_from_stops ? " (mechanical stops less a margin)" : " (the deployment's)") + RateText(rig, output_labels);
}

void CheckReferencesInEnvelope(const Deployment& d) {
  if (auto why = OutsideEnvelope(d.rig, d.rig.reference)) throw ConfigError(d.path, LineOr(d.rig.reference_line, d.rig.line), "rig.reference", *why);
  for (const auto& a : d.schedule) {
    if (a.kind != ScheduledAction::Kind::kReference) continue;
    if (auto why = OutsideEnvelope(d.rig, a.reference)) throw ConfigError(d.path, a.line, "schedule.reference", *why);
  }
}

void CheckAgainstPlant(const Deployment& d, size_t num_states, std::span<const std::string_view> outputs,
                       std::span<const std::string_view> disturbances, std::span<const std::string_view> inputs) {
  auto names = [](std::span<const std::string_view> list) {
    std::string out;
    for (auto n : list) out += (out.empty() ? "" : ", ") + std::string(n);
    return out;
  };
  auto known = [](std::span<const std::string_view> list, const std::string& name) {
    return std::find(list.begin(), list.end(), name) != list.end();
  };
  const std::string& plant = d.rig.plant;
  if (!d.rig.reference.empty() && d.rig.reference.size() != outputs.size()) {
    throw ConfigError(d.path, LineOr(d.rig.reference_line, d.rig.line), "rig.reference",
                      "expected " + std::to_string(outputs.size()) + " values, one per output of " + plant + " (" + names(outputs) + "), got " +
                          std::to_string(d.rig.reference.size()));
  }
  for (const auto* bound : {&d.rig.output_min, &d.rig.output_max, &d.rig.output_rate_max}) {
    if (!bound->empty() && bound->size() != outputs.size()) {
      throw ConfigError(d.path, d.rig.line, bound == &d.rig.output_min ? "rig.output_min" : bound == &d.rig.output_max ? "rig.output_max" : "rig.output_rate_max",
                        "expected " + std::to_string(outputs.size()) + " values, one per output of " + plant + " (" + names(outputs) + ")");
    }
  }
  if (!d.sim.initial_state.empty() && d.sim.initial_state.size() != num_states) {
    throw ConfigError(d.path, LineOr(d.sim.initial_state_line, d.sim.line), "sim.initial_state",
                      "expected " + std::to_string(num_states) + " values, one per state of this " + plant + " model, got " +
                          std::to_string(d.sim.initial_state.size()));
  }
  for (const auto& ch : d.sim.sensors) {
    if (!known(outputs, ch.name)) {
      throw ConfigError(d.path, ch.line, "sim.sensors." + ch.name, "expected an output of " + plant + " (" + names(outputs) + ")");
    }
  }
  for (const auto& dist : d.sim.disturbances) {
    if (!known(disturbances, dist.input)) {
      throw ConfigError(d.path, dist.line, "sim.disturbances.input",
                        "expected a disturbance input of " + plant + " (" + names(disturbances) + "), got \"" + dist.input + "\"");
    }
  }
  for (const auto& a : d.schedule) {
    if (a.kind == ScheduledAction::Kind::kReference && a.reference.size() != outputs.size()) {
      throw ConfigError(d.path, a.line, "schedule.reference",
                        "expected " + std::to_string(outputs.size()) + " values, one per output of " + plant + " (" + names(outputs) + "), got " +
                            std::to_string(a.reference.size()));
    }
  }
  for (const auto& e : d.excitation) {
    if (!known(inputs, e.channel)) {
      throw ConfigError(d.path, e.line, "excitation.channel", "expected an input of " + plant + " (" + names(inputs) + "), got \"" + e.channel + "\"");
    }
  }
  for (const auto& f : d.sim.faults) {
    if (!f.channel.empty() && !known(outputs, f.channel)) {
      throw ConfigError(d.path, f.line, "sim.faults.channel", "expected an output of " + plant + " (" + names(outputs) + "), got \"" + f.channel + "\"");
    }
  }
}

std::vector<ExcitationConfig> ParseExcitation(const std::string& text, const std::string& source, double rate_hz) {
  const toml::table root = detail::ParseToml(text, source);
  Section top(&root, "", &source, 1);
  std::vector<ExcitationConfig> entries = detail::ReadExcitationEntries(top);
  top.Finish();  // only [[excitation]]
  detail::CheckExcitationAtRate(entries, rate_hz, source);
  return entries;
}

std::string ExcitationText(const std::vector<ExcitationConfig>& entries) {
  toml::table root;
  toml::array list;
  for (const auto& e : entries) list.push_back(detail::ExcitationTable(e));
  if (!list.empty()) root.insert("excitation", std::move(list));
  std::ostringstream out;
  out << toml::toml_formatter(root, toml::toml_formatter::default_flags & ~toml::format_flags::indentation);
  return out.str();
}

PlantSettings SimulatedPlantSettings(const Deployment& d) {
  PlantSettings out = d.plant;
  auto set = [](std::vector<Setting>& list, const Setting& s) -> Setting& {
    for (Setting& existing : list) {
      if (existing.key == s.key) return existing;
    }
    list.push_back(Setting{s.key, 1.0, s.line});
    return list.back();
  };
  for (const Setting& s : d.sim.truth_nominal) set(out.nominal, s) = s;
  for (const Setting& s : d.sim.truth_scale) {
    Setting& target = set(out.scale, s);
    if (std::holds_alternative<double>(target.value) && std::holds_alternative<double>(s.value)) {
      target.value = std::get<double>(target.value) * std::get<double>(s.value);
    } else {
      target = s;  // not a number: the plant refuses it by name
    }
  }
  return out;
}

ConfigError PlantSettingError(const Deployment& d, const SettingError& e) {
  return ConfigError(d.path, e.line() > 0 ? e.line() : 1, d.plant.table + "." + e.key(), e.what());
}

Deployment LoadDeployment(const std::string& path) { return ParseDeployment(detail::ReadText(path), path); }

}  // namespace rotorlab::config
