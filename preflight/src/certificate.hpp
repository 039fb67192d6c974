#pragma once
// The linear certificate (docs/sdk.md): the controller's small-signal behaviour at an operating
// point, identified from its responses to impulses on each measured output (the Eigensystem
// Realization Algorithm, Juang & Pappa 1985: a balanced realization from the SVD of the Hankel
// matrix of its Markov parameters), closed with the plant linearized there and discretized by ZOH
// at the control period; then the closed loop's spectral radius and, per plant input, the gain and
// phase margins of the loop broken at that input (the others closed). Not realtime-safe; pure.

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "rotorlab/control/state_space.hpp"
#include "rotorlab/preflight/preflight.hpp"

namespace rotorlab::preflight {

struct Certificate {
  double spectral_radius = 0.0;
  uint32_t controller_order = 0;
  std::vector<LoopMargins> margins;
};

/// markov[k] (n_u × n_y): the controller's u response k updates after a unit impulse on y (k = 0:
/// the direct feedthrough). plant: discrete (x⁺ = A x + B u, y = C x + D u) at the same period.
/// input_names: one per plant input. @throws std::invalid_argument on inconsistent sizes.
Certificate Certify(const control::StateSpace& plant, const std::vector<Eigen::MatrixXd>& markov, const std::vector<std::string>& input_names);

/// The lags of the Hankel matrix Realize builds from `markov_length` Markov parameters: 0 to 19,
/// then up to 40 more spaced geometrically to the longest the sequence allows (at most 60).
std::vector<size_t> HankelLags(size_t markov_length);

/// The ERA realization of `markov` (its order chosen by the Hankel singular values above
/// `relative_tolerance` of the largest that stand three decades above the data's noise floor).
/// Exposed for the tests.
control::StateSpace Realize(const std::vector<Eigen::MatrixXd>& markov, double sample_time_s, double relative_tolerance = 1e-8);

}  // namespace rotorlab::preflight
