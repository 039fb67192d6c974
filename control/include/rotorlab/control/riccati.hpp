#pragma once
// Algebraic Riccati equations through SLICOT SB02OD (deflating subspaces of the ordered
// generalized Schur form), with the solution checked by its residual:
//   CARE  Q + AᵀX + XA − (N + XB) R⁻¹ (N + XB)ᵀ = 0
//   DARE  X = AᵀXA − (N + AᵀXB)(R + BᵀXB)⁻¹(N + AᵀXB)ᵀ + Q
// and the optimal gains built on them:
//   LQR   u = −K x, K = R⁻¹(BᵀX + Nᵀ) (continuous), K = (R + BᵀXB)⁻¹(BᵀXA + Nᵀ) (discrete)
//   LQE   the steady-state Kalman filter of ẋ = A x + B u + G w, y = C x + v, E[wwᵀ] = W,
//         E[vvᵀ] = V: L = P Cᵀ V⁻¹ with P from the dual CARE (A → Aᵀ, B → Cᵀ, Q → G W Gᵀ, R → V)
// as Octave's control package defines lqr/lqe/care/dare (the reference values in the tests come
// from it: control/tests/reference/riccati_reference.m). Thesis eqs. 3.13–3.14 and 3.24–3.26.
// Not realtime-safe: configuration time (synthesis in a plugin's configure).

#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "rotorlab/common/result.hpp"

namespace rotorlab::control {

enum class RiccatiError : uint8_t {
  kDimensions,     ///< A, B, Q, R, N sizes do not fit
  kNotSymmetric,   ///< Q or R is not symmetric
  kSingularPencil, ///< SB02OD INFO = 1 (R singular, or no solution)
  kSchurFailed,    ///< INFO 2–4: QZ/QR or reordering failed
  kNoStabilizing,  ///< INFO 5, or the closed loop is not stable: no stabilising solution
  kResidual,       ///< the returned X does not satisfy the equation to the tolerance
};
const char* RiccatiErrorText(RiccatiError e) noexcept;

struct RiccatiSolution {
  Eigen::MatrixXd X;
  std::vector<std::complex<double>> closed_loop_poles;  ///< eig(A − B K), from the pencil
  double rcond = 0.0;                                   ///< SB02OD's reciprocal condition estimate
  double residual = 0.0;                                ///< ‖Ric(X)‖_F / max(1, ‖Q‖_F)
};

/// N may be empty (zero cross weighting). `tolerance` bounds the relative residual.
Result<RiccatiSolution, RiccatiError> SolveCare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                                const Eigen::MatrixXd& R, const Eigen::MatrixXd& N = {}, double tolerance = 1e-8);
Result<RiccatiSolution, RiccatiError> SolveDare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                                const Eigen::MatrixXd& R, const Eigen::MatrixXd& N = {}, double tolerance = 1e-8);

struct Gain {
  Eigen::MatrixXd K;  ///< LQR: u = −K x; LQE: the estimator gain L (x̂̇ = A x̂ + B u + L (y − C x̂))
  Eigen::MatrixXd X;  ///< the Riccati solution (P for the LQE)
  std::vector<std::complex<double>> poles;  ///< eig(A − B K), or eig(A − L C)
};

Result<Gain, RiccatiError> Lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                               const Eigen::MatrixXd& N = {});
Result<Gain, RiccatiError> Dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                const Eigen::MatrixXd& N = {});
/// The eigenvalues of a square matrix, sorted by real then imaginary part (for reports and tests).
std::vector<std::complex<double>> SortedEigenvalues(const Eigen::MatrixXd& m);

/// G may be empty (G = I: noise on every state, the thesis' L = I).
Result<Gain, RiccatiError> Lqe(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& C, const Eigen::MatrixXd& W,
                               const Eigen::MatrixXd& V);

}  // namespace rotorlab::control
