#pragma once
// A linear time-invariant system ẋ = A x + B u, y = C x + D u (sample_time_s = 0), or its discrete
// form x⁺ = A x + B u (sample_time_s > 0), and its discretization (issue 6):
//   ZOH     exact for piecewise-constant inputs: [A_d B_d; 0 I] = exp([A B; 0 0] T), by Eigen's
//           matrix exponential (Padé with scaling and squaring);
//   Tustin  the bilinear map s = (2/T)(z − 1)/(z + 1) (Franklin, Powell & Workman, §6.3.2).
// Not realtime-safe: dynamic Eigen matrices, configuration time.

#include <Eigen/Dense>

namespace rotorlab::control {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  double sample_time_s = 0.0;  ///< 0: continuous

  [[nodiscard]] Eigen::Index states() const noexcept { return A.rows(); }
  [[nodiscard]] Eigen::Index inputs() const noexcept { return B.cols(); }
  [[nodiscard]] Eigen::Index outputs() const noexcept { return C.rows(); }
};

/// @throws std::invalid_argument for a discrete system, inconsistent sizes or T ≤ 0.
StateSpace C2dZoh(const StateSpace& continuous, double sample_time_s);
/// @throws std::invalid_argument as C2dZoh, or if I − A T/2 is singular.
StateSpace C2dTustin(const StateSpace& continuous, double sample_time_s);

}  // namespace rotorlab::control
