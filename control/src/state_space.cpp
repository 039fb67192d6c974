#include "rotorlab/control/state_space.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <stdexcept>

namespace rotorlab::control {
namespace {

void CheckContinuous(const StateSpace& s, double t) {
  if (s.sample_time_s != 0.0) throw std::invalid_argument("c2d: the system is already discrete");
  if (!(t > 0.0)) throw std::invalid_argument("c2d: the sample time must be > 0");
  const auto n = s.A.rows();
  if (s.A.cols() != n || s.B.rows() != n || s.C.cols() != n || s.D.rows() != s.C.rows() || s.D.cols() != s.B.cols()) {
    throw std::invalid_argument("c2d: inconsistent A, B, C, D sizes");
  }
}

}  // namespace

StateSpace C2dZoh(const StateSpace& s, double t) {
  CheckContinuous(s, t);
  const auto n = s.states(), m = s.inputs();
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = s.A * t;
  augmented.topRightCorner(n, m) = s.B * t;
  const Eigen::MatrixXd e = augmented.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, m), s.C, s.D, t};
}

StateSpace C2dTustin(const StateSpace& s, double t) {
  CheckContinuous(s, t);
  const auto n = s.states();
  const Eigen::MatrixXd i = Eigen::MatrixXd::Identity(n, n);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(i - s.A * (t / 2.0));
  if (!lu.isInvertible()) throw std::invalid_argument("c2d Tustin: I - A T/2 is singular (a pole at s = 2/T)");
  const Eigen::MatrixXd inv = lu.inverse();
  // A_d = (I − AT/2)⁻¹(I + AT/2), B_d = (I − AT/2)⁻¹ B √T, C_d = √T C (I − AT/2)⁻¹,
  // D_d = D + C (I − AT/2)⁻¹ B T/2: the balanced form (as Octave's c2d uses), same transfer function.
  const double r = std::sqrt(t);
  return {inv * (i + s.A * (t / 2.0)), inv * s.B * r, s.C * inv * r, s.D + s.C * inv * s.B * (t / 2.0), t};
}

}  // namespace rotorlab::control
