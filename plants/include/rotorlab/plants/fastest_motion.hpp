#pragma once
// How fast a plant's stopped coordinates can move: the speed bound behind the default rate
// envelope (docs/plants.md, "Rate envelope"). Not realtime-safe (configuration time).

#include <cstdint>
#include <vector>

#include "rotorlab/plants/plant.hpp"

namespace rotorlab::plants {

/// The fastest |dy/dt| of an output [output units/s].
struct OutputSpeed {
  size_t output;
  double max_per_s;
};

/// For every output measured by a mechanical stop: the largest |dy/dt| the model reaches, from
/// rest, under every two-phase bang-bang input (each input at its minimum or maximum, held for
/// `phase_s`, then every corner again for `phase_s`: straight dashes from stop to stop and
/// reversals with the rotors spun up the other way), integrated by RK4 with step `step_s` and the
/// stops applied. Outputs without a stop are not listed (nothing bounds them).
std::vector<OutputSpeed> FastestStopToStopMotion(const Plant& plant, double phase_s = 6.0, double step_s = 0.002);

/// The largest |dy/dt| of each output under `switches` random bang-bang inputs (each input at a
/// random corner, held for a uniform 0.05..2 s), from rest, same integration; for tests of the bound
/// above. Indexed by output.
std::vector<double> FastestRandomMotion(const Plant& plant, uint64_t seed, int switches, double step_s = 0.001);

}  // namespace rotorlab::plants
