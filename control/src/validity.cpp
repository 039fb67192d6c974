#include "rotorlab/control/validity.hpp"

#include <algorithm>

namespace rotorlab::control {

void TrapezoidalValidity(std::span<const double> points, double x, std::span<double> phi) noexcept {
  const size_t n = points.size();
  std::fill(phi.begin(), phi.end(), 0.0);
  if (n == 0) return;
  if (n == 1 || x <= points.front()) {
    phi[0] = 1.0;
    return;
  }
  if (x >= points.back()) {
    phi[n - 1] = 1.0;
    return;
  }
  // Between p_k and p_{k+1}: Φ_k falls from 1 to 0 over [25 %, 75 %] of the spacing, Φ_{k+1} rises.
  size_t k = 0;
  while (k + 2 < n && x >= points[k + 1]) ++k;
  const double lo = points[k] + 0.25 * (points[k + 1] - points[k]), hi = points[k] + 0.75 * (points[k + 1] - points[k]);
  const double rise = std::clamp((x - lo) / (hi - lo), 0.0, 1.0);
  phi[k] = 1.0 - rise;
  phi[k + 1] = rise;
}

}  // namespace rotorlab::control
