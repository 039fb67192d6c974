#include "lqg_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rotorlab/common/json.hpp"
#include "rotorlab/control/integrators.hpp"
#include "rotorlab/control/json_matrix.hpp"
#include "rotorlab/control/riccati.hpp"
#include "rotorlab/plants/linearize.hpp"

namespace rotorlab::laws {
namespace {

namespace tb = plants::trms;
namespace ta = plants::trms_ta;

Eigen::MatrixXd Diagonal(const std::vector<double>& d, Eigen::Index n, const char* what) {
  if (static_cast<Eigen::Index>(d.size()) != n) {
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(n) + " diagonal entries, got " + std::to_string(d.size()));
  }
  for (double v : d) {
    if (!std::isfinite(v) || v < 0.0) throw std::invalid_argument(std::string(what) + ": entries must be finite and >= 0");
  }
  Eigen::VectorXd v(n);
  std::copy(d.begin(), d.end(), v.data());
  return v.asDiagonal();
}

// The trim state and input at elevation el (T-A without its input limit: the spec's T-A design
// point needs −2.6 V of tail at 0.5 rad, beyond the ±2.5 V the rig allows). Realtime-safe: used at
// the design point and whenever the reference changes.
bool TrimAt(const LqgConfig& c, const plants::Plant& model, double el, std::span<double> x, std::span<double> u) noexcept {
  std::fill(x.begin(), x.end(), 0.0);
  if (c.model == TrmsModel::kTA) {
    const auto t = ta::TrimTA(el, static_cast<const ta::TrmsTA&>(model).params());
    x[ta::kEl] = el;
    x[ta::kMainMomentum] = x[ta::kReactionFilter] = t.main_momentum;
    x[ta::kTailMomentum] = t.tail_momentum;
    u[0] = t.main_input_v;
    u[1] = t.tail_input_v;
    return true;
  }
  return model.Trim(el, x, u).ok();
}

}  // namespace

std::unique_ptr<plants::Plant> MakeLqgModel(const LqgConfig& c) {
  if (c.model == TrmsModel::kTA) {
    ta::TaParams p;
    p.input_limit_v = c.input_limit;
    p.k_c = c.ta_k_c;
    return std::make_unique<ta::TrmsTA>(p);
  }
  tb::TbParams p = c.tb;
  p.printed_main_polynomial = c.printed_main_polynomial;
  p.input_limit = c.input_limit;
  return std::make_unique<tb::TrmsTB>(p);
}

LqgDesign LqgDesign::Synthesize(const LqgConfig& c, const plants::Plant& model) {
  const auto n = static_cast<Eigen::Index>(model.num_states());
  LqgDesign d;
  if (c.nominal == LqgNominal::kThesisZero) {
    d.x_design = Eigen::VectorXd::Zero(n);  // (q°, u°) = (0, 0) as printed: not an equilibrium of T-B (D16)
    d.u_design = Eigen::VectorXd::Zero(2);
  } else {
    d.x_design = Eigen::VectorXd::Zero(n);
    d.u_design = Eigen::VectorXd::Zero(2);
    if (!TrimAt(c, model, c.design_elevation_rad, std::span<double>(d.x_design.data(), static_cast<size_t>(n)), std::span<double>(d.u_design.data(), 2))) {
      throw std::invalid_argument("design_elevation: no trim at " + std::to_string(c.design_elevation_rad) + " rad within the input limit");
    }
  }
  const plants::StateSpace lin = plants::Linearize(model, d.x_design, d.u_design);
  d.A = lin.A;
  d.B = lin.B;
  d.C = lin.C;
  if (!c.full_jacobian) {
    // The thesis' decoupled subsystems (2.27–2.30): the rotors' cross reactions are "uncertainty".
    if (c.model == TrmsModel::kTB) {
      d.A(tb::kAzRate, tb::kMainDrive) = d.A(tb::kElRate, tb::kTailDrive) = 0.0;
      d.B(tb::kAzRate, tb::kMain) = d.B(tb::kElRate, tb::kTail) = 0.0;
    } else {
      d.A(ta::kAzRate, ta::kMainMomentum) = d.A(ta::kAzRate, ta::kReactionFilter) = 0.0;
    }
  }
  d.Q = Diagonal(c.q, n, "q");
  d.R = Diagonal(c.r, 2, "r");
  d.W = Diagonal(c.w, n, "w");
  d.N = Diagonal(c.n, 2, "n");
  if ((d.R.diagonal().array() <= 0.0).any() || (d.N.diagonal().array() <= 0.0).any()) throw std::invalid_argument("r and n must be > 0");

  Eigen::MatrixXd A = d.A, B = d.B, Q = d.Q;
  if (c.integral) {
    // ξ̇ = y − r: two integrators of the measured angles appended to the state.
    A = Eigen::MatrixXd::Zero(n + 2, n + 2);
    A.topLeftCorner(n, n) = d.A;
    A.bottomLeftCorner(2, n) = d.C;
    B = Eigen::MatrixXd::Zero(n + 2, 2);
    B.topRows(n) = d.B;
    Q = Eigen::MatrixXd::Zero(n + 2, n + 2);
    Q.topLeftCorner(n, n) = d.Q;
    Q.bottomRightCorner(2, 2) = Diagonal(c.q_integral, 2, "q_integral");
  }
  const auto k = control::Lqr(A, B, Q, d.R);
  if (!k.ok()) throw std::invalid_argument(std::string("LQR: ") + control::RiccatiErrorText(k.error()));
  d.K = k.value().K;
  d.closed_loop_poles = k.value().poles;
  const auto l = control::Lqe(d.A, {}, d.C, d.W, d.N);
  if (!l.ok()) throw std::invalid_argument(std::string("Kalman filter: ") + control::RiccatiErrorText(l.error()));
  d.L = l.value().K;
  d.estimator_poles = control::SortedEigenvalues(d.A - d.L * d.C);
  return d;
}

std::string LqgDesign::Json() const {
  json::Writer w;
  auto matrix = [&w](const char* key, const Eigen::MatrixXd& m) { control::WriteMatrix(w.Key(key), m); };
  w.BeginObject();
  matrix("A", A);
  matrix("B", B);
  matrix("C", C);
  matrix("Q", Q);
  matrix("R", R);
  matrix("W", W);
  matrix("N", N);
  matrix("K", K);
  matrix("L", L);
  w.Key("closed_loop_poles").BeginArray();
  for (auto p : closed_loop_poles) w.BeginArray().Number(p.real()).Number(p.imag()).EndArray();
  w.EndArray().EndObject();
  return w.str();
}

LqgLaw::LqgLaw(const LqgConfig& config) : config_(config), model_(MakeLqgModel(config)) {
  design_ = LqgDesign::Synthesize(config_, *model_);
  n_x_ = static_cast<int>(model_->num_states());
  K_x_ = design_.K.leftCols(n_x_);
  if (config_.integral) K_xi_ = design_.K.rightCols(2);
  L_ = design_.L;
  x_hat_ = Vector::Zero(n_x_);
  x_nominal_ = Vector::Zero(n_x_);
}

void LqgLaw::RefreshNominal(const std::array<double, 2>& r) noexcept {
  if (r == nominal_for_) return;
  nominal_for_ = r;
  if (config_.nominal == LqgNominal::kThesisZero) {
    x_nominal_.setZero();
    u_nominal_ = {0.0, 0.0};
  } else {
    // The trim is recomputed only when the reference changes (bisection on the polynomials), in
    // fixed buffers: no heap.
    std::array<double, 16> xs{};
    std::array<double, 2> us{};
    if (!TrimAt(config_, *model_, r[1], std::span<double>(xs.data(), static_cast<size_t>(n_x_)), us)) {
      // Unreachable (T-B with the printed ω_m above ≈ 0.59 rad): full drive; the loop saturates.
      us = {config_.input_limit, 0.0};
      xs[tb::kMainDrive] = config_.input_limit;
    }
    for (int i = 0; i < n_x_; ++i) x_nominal_[i] = xs[static_cast<size_t>(i)];
    u_nominal_ = us;
  }
  x_nominal_[0] = r[0];  // az° and el° are the reference
  x_nominal_[1] = r[1];
}

std::array<double, 2> LqgLaw::Control() const noexcept {
  const Eigen::Vector2d xi(xi_[0], xi_[1]);
  const Eigen::Vector2d u = Eigen::Vector2d(u_nominal_[0], u_nominal_[1]) - K_x_ * (x_hat_ - x_nominal_) - K_xi_ * xi;
  return {u[0], u[1]};
}

void LqgLaw::Activate(const std::array<double, 2>& y, const std::array<double, 2>& r, const std::array<double, 2>& u_last) noexcept {
  RefreshNominal(r);
  x_hat_.setZero();
  x_hat_[0] = y[0];
  x_hat_[1] = y[1];
  // The actuator states as they would be after holding u_last.
  if (config_.model == TrmsModel::kTA) {
    const auto& p = static_cast<const ta::TrmsTA&>(*model_).params();
    x_hat_[ta::kMainMomentum] = x_hat_[ta::kReactionFilter] = p.k1 * u_last[0] / p.t10;
    x_hat_[ta::kTailMomentum] = p.k2 * u_last[1] / p.t20;
  } else {
    x_hat_[tb::kMainDrive] = u_last[0];
    x_hat_[tb::kTailDrive] = u_last[1];
  }
  xi_ = {0.0, 0.0};
  if (config_.integral && std::abs(K_xi_.determinant()) > 1e-12) {
    // Choose ξ so that the first output is u_last: K_ξ ξ = u° − K_x (x̂ − x°) − u_last.
    const Eigen::Vector2d rhs =
        Eigen::Vector2d(u_nominal_[0], u_nominal_[1]) - K_x_ * (x_hat_ - x_nominal_) - Eigen::Vector2d(u_last[0], u_last[1]);
    const Eigen::Vector2d xi = K_xi_.partialPivLu().solve(rhs);
    xi_ = {xi[0], xi[1]};
  }
}

std::array<double, 2> LqgLaw::Update(const std::array<double, 2>& y, const std::array<double, 2>& r, double dt_s) noexcept {
  RefreshNominal(r);
  std::array<double, 2> u = Control();
  const double lim = config_.input_limit;
  bool saturated = false;
  for (double& v : u) {
    saturated = saturated || std::abs(v) > lim;
    v = std::clamp(v, -lim, lim);
  }
  // Integral action with conditional integration (no winding up against the limits).
  if (config_.integral && !saturated) {
    xi_[0] += (y[0] - r[0]) * dt_s;
    xi_[1] += (y[1] - r[1]) * dt_s;
  }
  // 3.26: predict with the nonlinear model and the applied input, correct with the constant gain.
  const Eigen::Vector2d meas(y[0], y[1]);
  auto f = [this, &meas](std::span<const double> x, std::span<const double> uu, std::span<double> xdot) noexcept {
    model_->Evaluate(x, uu, {}, xdot, plants::kSimulation);
    const Eigen::Vector2d innovation = meas - Eigen::Vector2d(x[0], x[1]);
    for (int i = 0; i < n_x_; ++i) xdot[static_cast<size_t>(i)] += L_.row(i).dot(innovation);
  };
  control::Rk4Step(f, std::span<double>(x_hat_.data(), static_cast<size_t>(n_x_)), std::span<const double>(u.data(), 2), dt_s);
  return u;
}

}  // namespace rotorlab::laws
