#include "rotorlab/plants/quadrotor_stand.hpp"

#include <cmath>

namespace rotorlab::plants::quadrotor::stand {

Status<TrimError> ThrustStand::Trim(double coordinate, std::span<double> x, std::span<double> u) const noexcept {
  if (!std::isfinite(coordinate) || coordinate < 0.0) return MakeErr(TrimError::kOutOfRange);
  if (coordinate > params_.max_speed_radps) return MakeErr(TrimError::kUnreachable);
  x[kSpeed] = u[0] = coordinate;
  return {};
}

}  // namespace rotorlab::plants::quadrotor::stand
