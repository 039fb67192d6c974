// `rotorlab plant info|linearize|trim <plant>`: the model tools (issue 3, docs/cli.md). They run
// the same plant code as the simulator, built from the same settings: the plant table of a
// deployment (-c) and/or --set key=value options. No DDS, no rig needed.
#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "commands.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/plants/linearize.hpp"
#include "rotorlab/plants/plant_factory.hpp"

namespace rotorlab::tools {
namespace {

// "true"/"false" → bool, a number → double, anything else → string.
Setting ParseSet(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--set expects key=value, got \"" + text + "\"");
  Setting s;
  s.key = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  if (value == "true" || value == "false") {
    s.value = value == "true";
  } else {
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    if (!value.empty() && end == value.c_str() + value.size()) s.value = number;
    else s.value = value;
  }
  return s;
}

// --set nominal.k_v=0.01 and --set scale.E=1.1 address the parameter tables.
PlantSettings Settings(const PlantOptions& o) {
  PlantSettings settings;
  settings.table = o.plant;
  if (!o.config_path.empty()) {
    const auto d = config::LoadDeployment(o.config_path);
    if (d.rig.plant != o.plant) {
      throw std::invalid_argument(o.config_path + " configures the plant \"" + d.rig.plant + "\", not \"" + o.plant + "\"");
    }
    settings = d.plant;
  }
  for (const std::string& text : o.sets) {
    Setting s = ParseSet(text);
    auto replace = [&s](std::vector<Setting>& list, std::string key) {
      s.key = std::move(key);
      std::erase_if(list, [&s](const Setting& e) { return e.key == s.key; });
      list.push_back(s);
    };
    if (s.key.rfind("nominal.", 0) == 0) replace(settings.nominal, s.key.substr(8));
    else if (s.key.rfind("scale.", 0) == 0) replace(settings.scale, s.key.substr(6));
    else replace(settings.options, s.key);
  }
  return settings;
}

// The plant and its parameter values, from the settings read once.
plants::BuiltPlant Build(const PlantOptions& o) {
  try {
    return plants::BuildPlant(o.plant, Settings(o));
  } catch (const SettingError& e) {
    throw std::invalid_argument("plant setting '" + e.key() + "': " + e.what());
  }
}

void Names(json::Writer& w, const char* key, std::span<const std::string_view> names) {
  w.Key(key).BeginArray();
  for (auto n : names) w.String(n);
  w.EndArray();
}

void MatrixJson(json::Writer& w, const char* key, const Eigen::MatrixXd& m) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = m;
  w.Key(key).Matrix(std::span<const double>(rm.data(), static_cast<size_t>(rm.size())), static_cast<size_t>(rm.rows()), static_cast<size_t>(rm.cols()));
}

void PrintMatrix(const char* name, const Eigen::MatrixXd& m, std::span<const std::string_view> rows, std::span<const std::string_view> cols) {
  std::printf("%s =\n%14s", name, "");
  for (auto c : cols) std::printf(" %12.*s", static_cast<int>(std::min<size_t>(c.size(), 12)), c.data());
  std::printf("\n");
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::printf("  %12.*s", static_cast<int>(std::min<size_t>(rows[i].size(), 12)), rows[i].data());
    for (Eigen::Index j = 0; j < m.cols(); ++j) std::printf(" %12.6g", std::abs(m(i, j)) < 1e-12 ? 0.0 : m(i, j));
    std::printf("\n");
  }
}

Eigen::VectorXd Vector(const std::vector<double>& values, size_t expected, const char* option, std::span<const std::string_view> names) {
  if (values.empty()) return Eigen::VectorXd::Zero(static_cast<Eigen::Index>(expected));
  if (values.size() != expected) {
    std::string list;
    for (auto n : names) list.append(list.empty() ? "" : ",").append(n);  // not "," + string: GCC 12 -O3 -Wrestrict (bug 105329)
    throw std::invalid_argument(std::string(option) + " expects " + std::to_string(expected) + " values (" + list + "), got " +
                                std::to_string(values.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

const char* TrimErrorText(plants::TrimError e) {
  return e == plants::TrimError::kUnreachable ? "no input within the limits holds the plant there" : "outside the model's domain";
}

}  // namespace

int RunPlantInfo(const PlantOptions& o) {
  const auto [plant, parameters] = Build(o);
  if (o.json) {
    json::Writer w;
    w.BeginObject().Key("plant").String(plant->name()).Key("description").String(plant->description());
    Names(w, "states", plant->state_names());
    Names(w, "inputs", plant->input_names());
    Names(w, "outputs", plant->output_names());
    Names(w, "disturbances", plant->disturbance_names());
    w.Key("input_unit").String(plant->input_unit()).Key("input_min").BeginArray();
    for (size_t i = 0; i < plant->num_inputs(); ++i) w.Number(plant->input_min(i));
    w.EndArray().Key("input_max").BeginArray();
    for (size_t i = 0; i < plant->num_inputs(); ++i) w.Number(plant->input_max(i));
    w.EndArray().Key("stops").BeginArray();
    for (const auto& stop : plants::StopRanges(*plant)) {
      w.BeginObject().Key("output").String(plant->output_names()[stop.output]).Key("min").Number(stop.min).Key("max").Number(stop.max).Key("max_speed").Number(stop.max_speed);
      w.Key("unit").String(plant->output_unit(stop.output)).EndObject();
    }
    w.EndArray().Key("trim_coordinate").String(plant->trim_coordinate()).Key("parameters").BeginObject();
    for (const auto& p : parameters) w.Key(p.name).BeginObject().Key("value").Number(p.value).Key("unit").String(p.unit).EndObject();
    w.EndObject().EndObject();
    std::printf("%s\n", w.str().c_str());
    return 0;
  }
  auto list = [](std::span<const std::string_view> names) {
    std::string out;
    for (auto n : names) out += (out.empty() ? "" : ", ") + std::string(n);
    return out;
  };
  std::printf("%s\n  states        %s\n  inputs        %s [%s], limits", std::string(plant->description()).c_str(),
              list(plant->state_names()).c_str(), list(plant->input_names()).c_str(), std::string(plant->input_unit()).c_str());
  for (size_t i = 0; i < plant->num_inputs(); ++i) std::printf(" [%g, %g]", plant->input_min(i), plant->input_max(i));
  std::printf("\n  outputs       %s\n  stops        ", list(plant->output_names()).c_str());
  const auto stops = plants::StopRanges(*plant);
  if (stops.empty()) std::printf(" none");
  for (const auto& stop : stops) {
    std::printf(" %s [%g, %g] %s (at most %g %s/s)", std::string(plant->output_names()[stop.output]).c_str(), stop.min, stop.max,
                std::string(plant->output_unit(stop.output)).c_str(), stop.max_speed, std::string(plant->output_unit(stop.output)).c_str());
  }
  std::printf("\n  disturbances  %s\n  trim by       %s\n  parameters\n", plant->disturbance_names().empty() ? "none" : list(plant->disturbance_names()).c_str(), std::string(plant->trim_coordinate()).c_str());
  for (const auto& p : parameters) std::printf("    %-18s %-14.8g %s\n", p.name.c_str(), p.value, p.unit.c_str());
  return 0;
}

int RunPlantLinearize(const PlantOptions& o, const std::vector<double>& x_values, const std::vector<double>& u_values) {
  const auto plant = Build(o).plant;
  const Eigen::VectorXd x = Vector(x_values, plant->num_states(), "--x", plant->state_names());
  const Eigen::VectorXd u = Vector(u_values, plant->num_inputs(), "--u", plant->input_names());
  const plants::StateSpace ss = plants::Linearize(*plant, x, u);
  if (o.json) {
    json::Writer w;
    w.BeginObject().Key("plant").String(plant->name());
    Names(w, "states", plant->state_names());
    Names(w, "inputs", plant->input_names());
    Names(w, "outputs", plant->output_names());
    w.Key("x").Numbers(std::span<const double>(x.data(), static_cast<size_t>(x.size())));
    w.Key("u").Numbers(std::span<const double>(u.data(), static_cast<size_t>(u.size())));
    MatrixJson(w, "A", ss.A);
    MatrixJson(w, "B", ss.B);
    MatrixJson(w, "C", ss.C);
    MatrixJson(w, "D", ss.D);
    w.EndObject();
    std::printf("%s\n", w.str().c_str());
    return 0;
  }
  std::printf("%s, linearized (central differences, no saturation or Coulomb terms)\n", std::string(plant->description()).c_str());
  PrintMatrix("A", ss.A, plant->state_names(), plant->state_names());
  PrintMatrix("B", ss.B, plant->state_names(), plant->input_names());
  PrintMatrix("C", ss.C, plant->output_names(), plant->state_names());
  PrintMatrix("D", ss.D, plant->output_names(), plant->input_names());
  return 0;
}

int RunPlantTrim(const PlantOptions& o, std::optional<double> elevation_rad, std::optional<double> altitude_m) {
  const auto plant = Build(o).plant;
  const bool wants_elevation = plant->trim_coordinate() == "elevation";
  const std::optional<double> coordinate = wants_elevation ? elevation_rad : altitude_m;
  if (!coordinate || (wants_elevation ? altitude_m.has_value() : elevation_rad.has_value())) {
    throw std::invalid_argument("the " + std::string(plant->name()) + " is trimmed by --" + (wants_elevation ? "elevation RAD" : "altitude M"));
  }
  std::vector<double> x(plant->num_states()), u(plant->num_inputs());
  const auto status = plant->Trim(*coordinate, x, u);
  if (!status.ok()) {
    std::fprintf(stderr, "rotorlab plant trim: no equilibrium of the %s at %s %g: %s\n", std::string(plant->name()).c_str(),
                 std::string(plant->trim_coordinate()).c_str(), *coordinate, TrimErrorText(status.error()));
    return 3;
  }
  if (o.json) {
    json::Writer w;
    w.BeginObject().Key("x").Numbers(x).Key("u").Numbers(u).EndObject();
    std::printf("%s\n", w.str().c_str());
    return 0;
  }
  std::printf("%s, equilibrium at %s = %g\n", std::string(plant->description()).c_str(), std::string(plant->trim_coordinate()).c_str(), *coordinate);
  for (size_t i = 0; i < x.size(); ++i) std::printf("  x %-16s %.10g\n", std::string(plant->state_names()[i]).c_str(), x[i]);
  for (size_t i = 0; i < u.size(); ++i) std::printf("  u %-16s %.10g %s\n", std::string(plant->input_names()[i]).c_str(), u[i], std::string(plant->input_unit()).c_str());
  return 0;
}

}  // namespace rotorlab::tools
