#pragma once
// Build a plant by its configured name and options. Not realtime-safe (configuration time).
// PlantOptions mirrors the plant tables of a deployment file (config/ may not depend on plants/,
// so the daemon and the drivers copy config::TrmsConfig into it).

#include <memory>
#include <string_view>

#include "rotorlab/plants/plant.hpp"

namespace rotorlab::plants {

struct TrmsOptions {
  bool clamp_speeds = true;
  bool printed_main_polynomial = false;
  double input_limit = 1.0;  ///< |u| ≤ input_limit [drive units]
};

struct PlantOptions {
  TrmsOptions trms;
};

/// @throws std::invalid_argument for an unknown plant name.
std::unique_ptr<Plant> MakePlant(std::string_view name, const PlantOptions& options = {});

}  // namespace rotorlab::plants
