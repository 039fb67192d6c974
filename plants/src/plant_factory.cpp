#include "rotorlab/plants/plant_factory.hpp"

#include <stdexcept>
#include <string>

#include "rotorlab/plants/trms.hpp"

namespace rotorlab::plants {

std::unique_ptr<Plant> MakePlant(std::string_view name, const PlantOptions& options) {
  if (name == "trms") {
    trms::TbParams p;
    p.clamp_speeds = options.trms.clamp_speeds;
    p.printed_main_polynomial = options.trms.printed_main_polynomial;
    p.input_limit = options.trms.input_limit;
    return std::make_unique<trms::TrmsTB>(p);
  }
  throw std::invalid_argument("unknown plant '" + std::string(name) + "' (known: trms)");
}

}  // namespace rotorlab::plants
