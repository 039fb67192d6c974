#pragma once
// The odd-symmetric static torque map a x|x| + b x of model-spec D9 and its inverse.
#include <cmath>

namespace rotorlab::plants::detail {

constexpr double OddQuadratic(double a, double b, double x) noexcept { return a * x * (x < 0 ? -x : x) + b * x; }

/// The x with a x|x| + b x = y (a, b > 0: the map is strictly increasing, so the root is unique).
inline double InverseOddQuadratic(double a, double b, double y) noexcept {
  const double magnitude = std::abs(y);
  const double root = a > 0.0 ? (-b + std::sqrt(b * b + 4.0 * a * magnitude)) / (2.0 * a) : magnitude / b;
  return y < 0.0 ? -root : root;
}

}  // namespace rotorlab::plants::detail
