#include "rotorlab/plants/linearize.hpp"

#include <stdexcept>
#include <string>

#include "rotorlab/control/numerical_jacobian.hpp"

namespace rotorlab::plants {

StateSpace Linearize(const Plant& plant, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  const auto n = static_cast<Eigen::Index>(plant.num_states());
  const auto m = static_cast<Eigen::Index>(plant.num_inputs());
  const auto p = static_cast<Eigen::Index>(plant.num_outputs());
  if (x.size() != n) throw std::invalid_argument("expected " + std::to_string(n) + " state values, got " + std::to_string(x.size()));
  if (u.size() != m) throw std::invalid_argument("expected " + std::to_string(m) + " input values, got " + std::to_string(u.size()));
  auto f = [&plant](std::span<const double> xs, std::span<const double> us, std::span<double> xdot) noexcept {
    plant.Evaluate(xs, us, {}, xdot, kJacobian);
  };
  const control::Linearization lin = control::NumericalJacobian(f, x, u);
  // h(x) does not depend on u; differentiate it the same way (it may carry an offset).
  auto h = [&plant](std::span<const double> xs, std::span<const double>, std::span<double> y) noexcept { plant.Output(xs, y); };
  StateSpace ss{lin.A, lin.B, Eigen::MatrixXd::Zero(p, n), Eigen::MatrixXd::Zero(p, m), 0.0};
  Eigen::VectorXd yp(p), ym(p);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double step = 1e-6 * std::max(1.0, std::abs(x[j]));
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += step;
    xm[j] -= step;
    h(std::span<const double>(xp.data(), n), {}, std::span<double>(yp.data(), p));
    h(std::span<const double>(xm.data(), n), {}, std::span<double>(ym.data(), p));
    ss.C.col(j) = (yp - ym) / (2.0 * step);
  }
  return ss;
}

}  // namespace rotorlab::plants
