#include "rotorlab/plants/linearized_plant.hpp"

#include "rotorlab/control/fixed_vector.hpp"

#include <stdexcept>
#include <utility>

#include "rotorlab/plants/linearize.hpp"

namespace rotorlab::plants {

LinearizedPlant::LinearizedPlant(std::unique_ptr<Plant> plant, double coordinate) : inner_(std::move(plant)) {
  const size_t n = inner_->num_states(), m = inner_->num_inputs();
  x_trim_.assign(n, 0.0);
  u_trim_.assign(m, 0.0);
  if (!inner_->Trim(coordinate, x_trim_, u_trim_).ok()) {
    throw std::invalid_argument("no equilibrium of the " + std::string(inner_->name()) + " model at " + std::string(inner_->trim_coordinate()) +
                                " " + std::to_string(coordinate) + " to linearize at");
  }
  const StateSpace ss = Linearize(*inner_, Eigen::Map<const Eigen::VectorXd>(x_trim_.data(), static_cast<Eigen::Index>(n)),
                                  Eigen::Map<const Eigen::VectorXd>(u_trim_.data(), static_cast<Eigen::Index>(m)));
  a_.resize(n * n);
  b_.resize(n * m);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) a_[i * n + j] = ss.A(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    for (size_t j = 0; j < m; ++j) b_[i * m + j] = ss.B(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  }
  f_trim_.assign(n, 0.0);
  inner_->Evaluate(x_trim_, u_trim_, {}, f_trim_, kJacobian);  // ≈ 0 at an equilibrium; kept for the disturbance term
  description_ = std::string(inner_->description()) + ", linearized at " + std::string(inner_->trim_coordinate()) + " " + std::to_string(coordinate) +
                 " (eq. 2.16), inputs unsaturated";
}

void LinearizedPlant::Evaluate(std::span<const double> x, std::span<const double> u, std::span<const double> d, std::span<double> xdot,
                               Evaluation /*mode*/) const noexcept {
  const size_t n = x_trim_.size(), m = u_trim_.size();
  for (size_t i = 0; i < n; ++i) {
    double v = 0.0;
    for (size_t j = 0; j < n; ++j) v += a_[i * n + j] * (x[j] - x_trim_[j]);
    for (size_t j = 0; j < m; ++j) v += b_[i * m + j] * (u[j] - u_trim_[j]);
    xdot[i] = v;
  }
  if (d.empty()) return;
  // The disturbance's own effect at the trim (the torques enter the models linearly).
  double with_d[control::kMaxStates] = {};  // n states at most
  inner_->Evaluate(x_trim_, u_trim_, d, std::span<double>(with_d, n), kJacobian);
  for (size_t i = 0; i < n; ++i) xdot[i] += with_d[i] - f_trim_[i];
}

}  // namespace rotorlab::plants
