#include "rotorlab/plants/plant_factory.hpp"

#include <stdexcept>
#include <string>

#include "rotorlab/plants/trms.hpp"

namespace rotorlab::plants {

std::unique_ptr<Plant> MakePlant(std::string_view name) {
  if (name == "trms") return std::make_unique<trms::TrmsTB>();
  throw std::invalid_argument("unknown plant '" + std::string(name) + "' (known: trms)");
}

}  // namespace rotorlab::plants
