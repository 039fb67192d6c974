#pragma once
// Neighboring-optimal LQG for the TRMS, thesis ch. 3 as docs/models.md §4.1 specifies it:
//   u = u°(r) − K (x̂ − x°(r)) [− K_ξ ξ]                   (3.14; optional integral action ξ̇ = y − r)
//   x̂̇ = f(x̂, u) + L (y − H x̂)                              (3.26: nonlinear prediction, constant gain)
// with K = lqr(A, B, Q, R) and L = lqe(A, I, H, W, N) from the plant's linearization at one design
// point, synthesized at configure time (SLICOT through control/riccati.hpp). The nominal (x°, u°)
// is the hover trim for the reference (default, D16) or the thesis' literal (0, 0) ("thesis_zero").
// The Jacobian is the thesis' block-diagonal one (T-B: the cross terms a36, a45, b3, b4 zeroed)
// or the full one. Works on the T-B and the T-A models.
//
// Design (LqgDesign::Synthesize) is configuration time. LqgLaw::Activate and Update are
// realtime-safe: fixed-capacity Eigen types, the trim recomputed only when the reference changes.

#include <Eigen/Dense>
#include <array>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "rotorlab/plants/plant.hpp"
#include "rotorlab/plants/trms.hpp"
#include "rotorlab/plants/trms_ta.hpp"

namespace rotorlab::laws {

/// The TRMS model the controller is designed on and predicts with (docs/models.md §1).
enum class TrmsModel : uint8_t { kTB, kTA };
/// The nominal point: the reference's trim (D16), or the thesis' literal (0, 0).
enum class LqgNominal : uint8_t { kTrim, kThesisZero };

struct LqgConfig {
  TrmsModel model = TrmsModel::kTB;
  LqgNominal nominal = LqgNominal::kTrim;
  bool full_jacobian = false;             ///< false: the thesis' block-diagonal Jacobian (T-B)
  bool integral = false;                  ///< integral action on az and el
  double design_elevation_rad = 0.0;      ///< the fixed design point: trim(el = this)
  std::vector<double> q, r, w, n;          ///< diagonals of Q (states), R (inputs), W (process), N (measurement)
  std::vector<double> q_integral{10.0, 10.0};  ///< Q of the integrator states
  bool printed_main_polynomial = false;   ///< T-B: trim and model with the thesis' printed ω_m
  double input_limit = 1.0;               ///< the rig's |u| limit
  double ta_k_c = -0.2;                   ///< T-A: the tail's reaction coefficient k_c (as the plant's [trms.nominal] k_c)
  /// T-B: the design model's parameters (the rig's, when the host passes them: plant_parameters);
  /// input_limit and printed_main_polynomial above override theirs.
  plants::trms::TbParams tb{};
};

/// What was synthesized; `rotorlab design` prints it.
struct LqgDesign {
  Eigen::MatrixXd A, B, C, Q, R, W, N;   ///< design model and weights (C = H, measuring az, el)
  Eigen::MatrixXd K;                     ///< state feedback, n_u × n_x (plus K_xi columns with integral action)
  Eigen::MatrixXd L;                     ///< estimator gain, n_x × n_y
  Eigen::VectorXd x_design, u_design;    ///< the design point
  std::vector<std::complex<double>> closed_loop_poles, estimator_poles;

  /// @throws std::invalid_argument naming what is wrong (weights, a failed Riccati solution).
  static LqgDesign Synthesize(const LqgConfig& config, const plants::Plant& model);
  /// `rotorlab design --json`: {"A","B","C","Q","R","W","N","K","L","closed_loop_poles"}, matrices as
  /// arrays of rows, poles as [re, im] pairs; u = u° − K (x̂ − x°) and L the estimator gain.
  [[nodiscard]] std::string Json() const;
};

/// The TRMS model the LQG predicts with, built from the config (T-B or T-A).
std::unique_ptr<plants::Plant> MakeLqgModel(const LqgConfig& config);

class LqgLaw {
 public:
  static constexpr int kMaxStates = 9;  // T-A's 7 plus two integrators
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates, 1>;

  /// Not realtime-safe. @throws std::invalid_argument.
  explicit LqgLaw(const LqgConfig& config);

  /// Bumpless start: x̂ from the measurement and the steady state of the last command; with
  /// integral action ξ chosen so that the first output equals u_last. Realtime-safe.
  void Activate(const std::array<double, 2>& y, const std::array<double, 2>& r, const std::array<double, 2>& u_last) noexcept;
  /// One step of dt_s: returns [main, tail], saturated. Realtime-safe.
  std::array<double, 2> Update(const std::array<double, 2>& y, const std::array<double, 2>& r, double dt_s) noexcept;

  [[nodiscard]] const LqgDesign& design() const noexcept { return design_; }
  [[nodiscard]] const Vector& estimate() const noexcept { return x_hat_; }

 private:
  void RefreshNominal(const std::array<double, 2>& r) noexcept;
  /// u = u° − K_x (x̂ − x°) − K_ξ ξ, before saturation.
  [[nodiscard]] std::array<double, 2> Control() const noexcept;

  LqgConfig config_;
  std::unique_ptr<plants::Plant> model_;
  LqgDesign design_;
  int n_x_ = 6;
  Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, kMaxStates> K_x_;
  Eigen::Matrix<double, 2, 2> K_xi_ = Eigen::Matrix<double, 2, 2>::Zero();
  Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxStates, 2> L_;
  Vector x_hat_, x_nominal_;
  std::array<double, 2> u_nominal_{}, xi_{}, nominal_for_{1e300, 1e300};
};

}  // namespace rotorlab::laws
