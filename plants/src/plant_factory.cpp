#include "rotorlab/plants/plant_factory.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <tuple>

#include "rotorlab/plants/ce150.hpp"
#include "rotorlab/plants/linearized_plant.hpp"
#include "rotorlab/plants/plant_settings.hpp"
#include "rotorlab/plants/quadrotor.hpp"
#include "rotorlab/plants/quadrotor_stand.hpp"
#include "rotorlab/plants/trms.hpp"
#include "rotorlab/plants/trms_ta.hpp"

namespace rotorlab::plants {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The twin-rotor models' `elevation_stops`, `azimuth_stops`, `elevation_speed_max` and
// `azimuth_speed_max` options, into any parameter struct with el_/az_stop_min/max_rad and
// el_/az_speed_max_radps (T-B, T-A, CE-150).
template <typename Params>
void ReadStops(OptionReader& options, Params& p) {
  p.el_speed_max_radps = options.Number("elevation_speed_max", p.el_speed_max_radps, 1e-3, 1e3);
  p.az_speed_max_radps = options.Number("azimuth_speed_max", p.az_speed_max_radps, 1e-3, 1e3);
  std::tie(p.el_stop_min_rad, p.el_stop_max_rad) = options.Interval("elevation_stops", {p.el_stop_min_rad, p.el_stop_max_rad}, -kPi, kPi);
  std::tie(p.az_stop_min_rad, p.az_stop_max_rad) = options.Interval("azimuth_stops", {p.az_stop_min_rad, p.az_stop_max_rad}, -4 * kPi, 4 * kPi);
}

// Each builder reads its options, applies nominal values and scales, and hands back the plant and
// its final parameter list.
std::vector<ParameterValue> Values(const std::vector<NumberRef>& refs) {
  std::vector<ParameterValue> out;
  for (const auto& r : refs) out.push_back({std::string(r.name), std::string(r.unit), *r.value});
  return out;
}

BuiltPlant BuildTrms(const PlantSettings& s) {
  OptionReader options(s);
  const std::string model = options.String("model", std::string(DefaultModel("trms")), {"TB", "TA"});
  if (model == "TA") {
    trms_ta::TaParams p;
    p.input_limit_v = options.Number("input_limit", 2.5, 0.01, 24.0);
    ReadStops(options, p);
    options.Finish();
    const auto refs = trms_ta::ParameterRefs(p);
    ApplyParameterSettings(s, refs);
    return {std::make_unique<trms_ta::TrmsTA>(p), Values(refs)};
  }
  trms::TbParams p;
  if (options.String("params", "thesis", {"thesis", "S1"}) == "S1") trms::UseS1Parameters(p);
  p.clamp_speeds = options.Bool("clamp_speeds", true);
  p.printed_main_polynomial = options.Bool("printed_main_polynomial", false);
  p.input_limit = options.Number("input_limit", 1.0, 0.01, 1.0);
  const bool rest_zero = options.String("elevation_zero", "horizontal", {"horizontal", "rest"}) == "rest";
  ReadStops(options, p);
  options.Finish();
  const auto refs = trms::ParameterRefs(p);
  ApplyParameterSettings(s, refs);
  if (rest_zero) p.elevation_offset_rad = -trms::RestElevation(p);  // D7: the encoder reads 0 at rest
  return {std::make_unique<trms::TrmsTB>(p), Values(refs)};
}

BuiltPlant BuildCe150(const PlantSettings& s) {
  OptionReader options(s);
  ce150::Ce150Params p;
  p.reciprocal_inertia = options.String("inertia_mode", "literal", {"literal", "reciprocal"}) == "reciprocal";
  p.gyro_sign = options.NumberIn("gyro_sign", 1.0, {1.0, -1.0}, "+1 (eq. 2.1) or -1 (eq. 2.12b)");
  p.full_azimuth_geometry = options.Bool("full_azimuth_geometry", false);
  p.input_limit_mu = options.Number("input_limit", 1.0, 0.01, 1.0);
  if (p.reciprocal_inertia) {  // multiplying by I and I_φ makes the beam some 600 times faster
    p.el_speed_max_radps = ce150::kReciprocalElSpeedMaxRadps;
    p.az_speed_max_radps = ce150::kReciprocalAzSpeedMaxRadps;
  }
  // The thesis simulated Ch. 4 on eq. 2.16, the model linearized at an operating point, unsaturated.
  const bool linearized = options.String("model", std::string(DefaultModel("ce150")), {"nonlinear", "linearized"}) == "linearized";
  const double linearize_at = options.Number("linearize_at", 0.0, 0.0, kPi);
  ReadStops(options, p);
  options.Finish();
  const auto refs = ce150::ParameterRefs(p);
  ApplyParameterSettings(s, refs);
  auto plant = std::make_unique<ce150::Ce150>(p);
  if (linearized) return {std::make_unique<LinearizedPlant>(std::move(plant), linearize_at), Values(refs)};
  return {std::move(plant), Values(refs)};
}

BuiltPlant BuildQuadrotor(const PlantSettings& s) {
  OptionReader options(s);
  quadrotor::QuadParams p;
  // The thrust stand of thesis Fig. 6.4 (one rotor on a balance) shares the flight model's parameters.
  const bool stand = options.String("model", std::string(DefaultModel("quadrotor")), {"flight", "stand"}) == "stand";
  p.ground = options.Bool("ground", true);
  options.Finish();
  const auto refs = quadrotor::ParameterRefs(p);
  ApplyParameterSettings(s, refs);
  if (stand) {
    if (!(p.motor_tau_s > 0.0)) {
      throw std::invalid_argument("quadrotor.nominal.motor_tau: the thrust stand (model = \"stand\") needs the motor lag, > 0 s (its outputs follow the rotor's speed)");
    }
    return {std::make_unique<quadrotor::stand::ThrustStand>(p), Values(refs)};
  }
  return {std::make_unique<quadrotor::Quadrotor>(p), Values(refs)};
}

BuiltPlant Build(std::string_view name, const PlantSettings& settings) {
  if (name == "trms") return BuildTrms(settings);
  if (name == "ce150") return BuildCe150(settings);
  if (name == "quadrotor") return BuildQuadrotor(settings);
  throw std::invalid_argument("unknown plant '" + std::string(name) + "' (known: trms, ce150, quadrotor)");
}

}  // namespace

std::string_view DefaultModel(std::string_view plant) noexcept {
  if (plant == "trms") return "TB";
  if (plant == "ce150") return "nonlinear";
  if (plant == "quadrotor") return "flight";
  return "";
}

std::vector<std::string_view> KnownPlants() { return {"trms", "ce150", "quadrotor"}; }

std::unique_ptr<Plant> MakePlant(std::string_view name, const PlantSettings& settings) { return Build(name, settings).plant; }

BuiltPlant BuildPlant(std::string_view name, const PlantSettings& settings) { return Build(name, settings); }

std::vector<OutputRange> StopRanges(const Plant& plant) {
  std::vector<OutputRange> out;
  std::vector<double> x(plant.num_states()), y(plant.num_outputs());
  for (const MechanicalStop& stop : plant.stops()) {
    plant.RestState(x);
    x[stop.position_state] = stop.min;
    plant.Output(x, y);
    const double lo = y[stop.output];
    x[stop.position_state] = stop.max;
    plant.Output(x, y);
    out.push_back({stop.output, std::min(lo, y[stop.output]), std::max(lo, y[stop.output]), stop.max_speed});
  }
  return out;
}

std::vector<std::string> OutputLabels(const Plant& plant) {
  std::vector<std::string> out;
  for (size_t i = 0; i < plant.num_outputs(); ++i) out.push_back(std::string(plant.output_names()[i]) + "[" + std::string(plant.output_unit(i)) + "]");
  return out;
}

std::vector<std::string> InputLabels(const Plant& plant) {
  std::vector<std::string> out;
  for (auto name : plant.input_names()) out.push_back(std::string(name) + "[" + std::string(plant.input_unit()) + "]");
  return out;
}

}  // namespace rotorlab::plants
