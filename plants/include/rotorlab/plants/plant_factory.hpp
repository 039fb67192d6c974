#pragma once
// Build a plant by its configured name. Not realtime-safe (configuration time).

#include <memory>
#include <string_view>

#include "rotorlab/plants/plant.hpp"

namespace rotorlab::plants {

/// @throws std::invalid_argument for an unknown plant name.
std::unique_ptr<Plant> MakePlant(std::string_view name);

}  // namespace rotorlab::plants
