#include "rotorlab/config/campaign.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <sstream>

#include "section.hpp"

namespace rotorlab::config {
namespace {

namespace fs = std::filesystem;
using detail::NumberArray;
using detail::NumberOr;
using detail::ParseToml;
using detail::ReadText;
using detail::SubTable;

int LineOf(const toml::node* node) { return node == nullptr ? 1 : static_cast<int>(node->source().begin.line); }

// SplitMix64: a well-mixed 64-bit stream from any seed, the same everywhere.
uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
// In (0, 1): 53 random bits, never 0 (Box–Muller takes its log).
double Uniform01(uint64_t& state) { return (static_cast<double>(SplitMix64(state) >> 11) + 0.5) * 0x1.0p-53; }

// A controller parameter's value in the deployment the scenario runs ([controllers.NAME.params]).
std::optional<double> DeploymentParam(const toml::table& scenario, const std::string& scenario_path, const std::string& key) {
  const auto config_rel = scenario["experiment"]["config"].value<std::string>();
  if (!config_rel) return std::nullopt;
  const std::string config_path = (fs::path(scenario_path).parent_path() / *config_rel).string();
  const toml::table d = ParseToml(ReadText(config_path), config_path);
  std::string controller = scenario["experiment"]["controller"].value_or(std::string{});
  if (controller.empty()) controller = d["rig"]["controller"].value_or(std::string{});
  const toml::node* v = d["controllers"][controller]["params"][key].node();
  if (v == nullptr || !(v->is_integer() || v->is_floating_point())) return std::nullopt;
  return NumberOr(v, 0.0);
}

Varied ParseVaried(const std::string& name, const toml::node& node, bool grid, const CampaignSpec& spec, const toml::table& scenario) {
  Varied v;
  v.name = name;
  v.line = LineOf(&node);
  const std::string what = std::string(grid ? "grid." : "vary.") + name;
  const toml::table* t = node.as_table();
  if (t == nullptr) throw ConfigError(spec.path, v.line, what, "expected a table");
  const auto dot = name.find('.');
  const std::string head = name.substr(0, dot);
  v.key = dot == std::string::npos ? "" : name.substr(dot + 1);
  if (head == "plant" && !v.key.empty()) {
    v.target = VaryTarget::kPlant;
    v.base = NumberOr(scenario["plant"]["scale"][v.key].node(), 1.0);
  } else if (name == "noise.sigma") {
    v.target = VaryTarget::kNoise;
    v.key.clear();
    if (scenario["noise"]["sigma"].as_array() == nullptr) {
      throw ConfigError(spec.path, v.line, what, "the scenario " + spec.scenario_path + " has no [noise] sigma to scale");
    }
  } else if (head == "controller" && !v.key.empty()) {
    v.target = VaryTarget::kController;
    const toml::node* own = scenario["controller"]["params"][v.key].node();
    const std::optional<double> base = own != nullptr ? std::optional<double>(NumberOr(own, 0.0)) : DeploymentParam(scenario, spec.scenario_path, v.key);
    if (!base) throw ConfigError(spec.path, v.line, what, "the scenario's controller has no number parameter '" + v.key + "' (in its deployment or [controller.params])");
    v.base = *base;
  } else {
    throw ConfigError(spec.path, v.line, what, "expected plant.NAME, noise.sigma or controller.NAME");
  }
  auto pair = [&](const char* key) -> std::optional<std::pair<double, double>> {
    const toml::array* a = (*t)[key].as_array();
    if (a == nullptr) return std::nullopt;
    if (a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number()) throw ConfigError(spec.path, LineOf(a), what + "." + key, "expected two numbers");
    return std::pair{NumberOr(a->get(0), 0.0), NumberOr(a->get(1), 0.0)};
  };
  size_t kinds = 0;
  for (const auto& [k, val] : *t) {
    const std::string key(k.str());
    if (key != "uniform" && key != "normal" && key != "values") throw ConfigError(spec.path, LineOf(&val), what + "." + key, "unknown key (expected uniform, normal or values)");
    ++kinds;
  }
  if (kinds != 1) throw ConfigError(spec.path, v.line, what, grid ? "expected values = [...]" : "expected one of uniform = [lo, hi] or normal = [mean, sd]");
  if (grid) {
    const toml::array* a = (*t)["values"].as_array();
    if (a == nullptr || a->empty()) throw ConfigError(spec.path, v.line, what + ".values", "expected a non-empty array of factors");
    for (const auto& e : *a) {
      if (!e.is_number()) throw ConfigError(spec.path, LineOf(&e), what + ".values", "expected numbers");
      v.values.push_back(NumberOr(&e, 0.0));
    }
    v.distribution = VaryDistribution::kGrid;
  } else if (const auto u = pair("uniform")) {
    if (!(u->first < u->second)) throw ConfigError(spec.path, v.line, what + ".uniform", "expected lo < hi");
    v.distribution = VaryDistribution::kUniform;
    v.a = u->first;
    v.b = u->second;
  } else if (const auto n = pair("normal")) {
    if (!(n->second >= 0)) throw ConfigError(spec.path, v.line, what + ".normal", "expected a standard deviation >= 0");
    v.distribution = VaryDistribution::kNormal;
    v.a = n->first;
    v.b = n->second;
  } else {
    throw ConfigError(spec.path, v.line, what, "expected uniform = [lo, hi] or normal = [mean, sd] (values = [...] belongs in [grid.NAME])");
  }
  return v;
}

}  // namespace

CampaignSpec LoadCampaign(const std::string& path) {
  CampaignSpec spec;
  spec.path = path;
  const toml::table t = ParseToml(ReadText(path), path);
  for (const auto& [k, val] : t) {
    const std::string key(k.str());
    if (key != "scenario" && key != "runs" && key != "seed" && key != "vary" && key != "grid") {
      throw ConfigError(path, LineOf(&val), key, "unknown key (expected scenario, runs, seed, [vary.NAME], [grid.NAME])");
    }
  }
  const auto scenario_rel = t["scenario"].value<std::string>();
  if (!scenario_rel) throw ConfigError(path, 1, "scenario", "expected the scenario file (relative to this file)");
  spec.scenario_path = fs::absolute(fs::path(path).parent_path() / *scenario_rel).lexically_normal().string();
  spec.scenario_text = ReadText(spec.scenario_path);
  const toml::table scenario = ParseToml(spec.scenario_text, spec.scenario_path);
  const auto runs = t["runs"].value<int64_t>();
  if (!runs || *runs < 1 || *runs > 1'000'000) throw ConfigError(path, LineOf(t.get("runs")), "runs", "expected a whole number of runs, 1 ... 1000000");
  spec.runs = static_cast<uint64_t>(*runs);
  const auto seed = t["seed"].value<int64_t>();
  if (!seed || *seed < 0) throw ConfigError(path, LineOf(t.get("seed")), "seed", "expected a seed >= 0");
  spec.seed = static_cast<uint64_t>(*seed);
  for (const char* section : {"vary", "grid"}) {
    const toml::node* node = t.get(section);
    if (node == nullptr) continue;
    const toml::table* table = node->as_table();
    if (table == nullptr) throw ConfigError(path, LineOf(node), section, "expected tables [" + std::string(section) + ".NAME]");
    const bool grid = std::string(section) == "grid";
    for (const auto& [name, entry] : *table) {
      Varied v = ParseVaried(std::string(name.str()), entry, grid, spec, scenario);
      for (const auto& other : spec.vary) {
        if (other.name == v.name) throw ConfigError(path, v.line, v.name, "varied twice");
      }
      for (const auto& other : spec.grid) {
        if (other.name == v.name) throw ConfigError(path, v.line, v.name, "varied twice");
      }
      (grid ? spec.grid : spec.vary).push_back(std::move(v));
    }
  }
  if (CampaignRunCount(spec) > 10'000'000) throw ConfigError(path, 1, "runs", "more than 10 000 000 runs with the grid");
  return spec;
}

uint64_t CampaignRunCount(const CampaignSpec& spec) {
  uint64_t points = 1;
  for (const auto& g : spec.grid) points *= g.values.size();
  return spec.runs * points;
}

RunDraw DrawRun(const CampaignSpec& spec, uint64_t index) {
  RunDraw draw;
  draw.index = index;
  uint64_t state = spec.seed * 0xD1B54A32D192ED03ULL + index;
  (void)SplitMix64(state);
  // A scenario seed is a positive 31-bit number (0 would mean the deployment's).
  draw.seed = SplitMix64(state) % 2147483647ULL + 1;
  for (const auto& v : spec.vary) {
    if (v.distribution == VaryDistribution::kUniform) {
      draw.factors.push_back(v.a + (v.b - v.a) * Uniform01(state));
    } else {
      const double u1 = Uniform01(state), u2 = Uniform01(state);
      draw.factors.push_back(v.a + v.b * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2));
    }
  }
  // The grid point: runs consecutive indices share one, the last grid entry varying fastest.
  uint64_t point = index / spec.runs;
  std::vector<double> grid(spec.grid.size());
  for (size_t g = spec.grid.size(); g-- > 0;) {
    const auto n = spec.grid[g].values.size();
    grid[g] = spec.grid[g].values[point % n];
    point /= n;
  }
  draw.factors.insert(draw.factors.end(), grid.begin(), grid.end());
  return draw;
}

std::string RunScenarioText(const CampaignSpec& spec, const RunDraw& draw) {
  toml::table s = ParseToml(spec.scenario_text, spec.scenario_path);
  const std::string& file = spec.scenario_path;
  toml::table& experiment = SubTable(s, "experiment", file, "experiment");
  if (const auto config_rel = experiment["config"].value<std::string>()) {
    experiment.insert_or_assign("config", (fs::path(file).parent_path() / *config_rel).lexically_normal().string());
  }
  experiment.insert_or_assign("seed", static_cast<int64_t>(draw.seed));
  size_t i = 0;
  auto apply = [&](const Varied& v) {
    const double factor = draw.factors.at(i++);
    switch (v.target) {
      case VaryTarget::kPlant: SubTable(SubTable(s, "plant", file, "plant"), "scale", file, "plant.scale").insert_or_assign(v.key, v.base * factor); break;
      case VaryTarget::kController:
        SubTable(SubTable(s, "controller", file, "controller"), "params", file, "controller.params").insert_or_assign(v.key, v.base * factor);
        break;
      case VaryTarget::kNoise: {
        toml::table& noise = SubTable(s, "noise", file, "noise");
        std::vector<double> sigma;
        for (const auto& e : *noise["sigma"].as_array()) sigma.push_back(NumberOr(&e, 0.0) * factor);
        noise.insert_or_assign("sigma", NumberArray(sigma));
        break;
      }
    }
  };
  for (const auto& v : spec.vary) apply(v);
  for (const auto& v : spec.grid) apply(v);
  std::ostringstream out;
  out << "# campaign " << spec.path << ", run " << draw.index << " (written by rotorlab campaign)\n" << s << "\n";
  return out.str();
}

}  // namespace rotorlab::config
