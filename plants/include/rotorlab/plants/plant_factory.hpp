#pragma once
// Build a plant by its configured name from the plant table of a deployment (options, nominal
// values and scales; docs/plants.md lists every key). Not realtime-safe (configuration time).

#include <memory>
#include <string_view>
#include <vector>

#include "rotorlab/common/setting.hpp"
#include "rotorlab/plants/plant.hpp"

namespace rotorlab::plants {

/// The plant names MakePlant knows.
std::vector<std::string_view> KnownPlants();

/// The `model` option's default for a plant ("TB" for the TRMS, "nonlinear" for the CE-150; "" for a
/// plant without the option). Realtime-safe.
std::string_view DefaultModel(std::string_view plant) noexcept;

/// @throws std::invalid_argument for an unknown plant name, SettingError for a bad setting.
std::unique_ptr<Plant> MakePlant(std::string_view name, const PlantSettings& settings = {});

/// A plant and the numeric parameters it was built with, after its settings, as (name, unit,
/// value): for `rotorlab plant info` and the docs. @throws as MakePlant.
struct ParameterValue {
  std::string name;
  std::string unit;
  double value;
};
struct BuiltPlant {
  std::unique_ptr<Plant> plant;
  std::vector<ParameterValue> parameters;
};
BuiltPlant BuildPlant(std::string_view name, const PlantSettings& settings = {});

}  // namespace rotorlab::plants
