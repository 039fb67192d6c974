#include "rotorlab/control/riccati.hpp"

#include <algorithm>
#include <cmath>

extern "C" {
// SLICOT SB02OD (Fortran 77, gfortran calling convention: everything by reference, the lengths of
// the six CHARACTER arguments appended by value). See /usr/share/doc/libslicot-dev/doc/SB02OD.html.
void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo, const char* jobl, const char* sort, const int* n,
             const int* m, const int* p, const double* a, const int* lda, const double* b, const int* ldb, double* q, const int* ldq,
             double* r, const int* ldr, double* l, const int* ldl, double* rcond, double* x, const int* ldx, double* alfar, double* alfai,
             double* beta, double* s, const int* lds, double* t, const int* ldt, double* u, const int* ldu, const double* tol, int* iwork,
             double* dwork, const int* ldwork, int* bwork, int* info, size_t, size_t, size_t, size_t, size_t, size_t);
}

namespace rotorlab::control {
namespace {

bool Symmetric(const Eigen::MatrixXd& m) { return (m - m.transpose()).norm() <= 1e-10 * std::max(1.0, m.norm()); }

Result<RiccatiSolution, RiccatiError> Solve(bool discrete, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                            const Eigen::MatrixXd& R, const Eigen::MatrixXd& N_in, double tolerance) {
  const auto n = A.rows(), m = B.cols();
  const Eigen::MatrixXd N = N_in.size() == 0 ? Eigen::MatrixXd::Zero(n, m) : N_in;
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m || R.cols() != m || N.rows() != n || N.cols() != m || n == 0) {
    return MakeErr(RiccatiError::kDimensions);
  }
  if (!Symmetric(Q) || !Symmetric(R)) return MakeErr(RiccatiError::kNotSymmetric);

  const int ni = static_cast<int>(n), mi = static_cast<int>(m), p = 0;
  const int lds = 2 * ni + mi, ldu = 2 * ni;
  Eigen::MatrixXd q = Q, r = R, l = N, x(n, n);
  Eigen::VectorXd alfar(2 * n), alfai(2 * n), beta(2 * n);
  Eigen::MatrixXd s(lds, 2 * n + m), t(lds, 2 * n), u(ldu, 2 * n);
  const int ldwork = std::max({7 * (2 * ni + 1) + 16, 16 * ni, 2 * ni + mi, 3 * mi}) * 4;
  std::vector<double> dwork(static_cast<size_t>(ldwork));
  std::vector<int> iwork(static_cast<size_t>(std::max({1, mi, 2 * ni})));
  std::vector<int> bwork(static_cast<size_t>(2 * ni));
  double rcond = 0.0;
  const double tol = 0.0;  // SLICOT's default (machine epsilon)
  int info = 0;
  const char* dico = discrete ? "D" : "C";
  const bool zero_l = N.isZero(0.0);
  sb02od_(dico, "B", "N", "U", zero_l ? "Z" : "N", "S", &ni, &mi, &p, A.data(), &ni, B.data(), &ni, q.data(), &ni, r.data(), &mi, l.data(),
          &ni, &rcond, x.data(), &ni, alfar.data(), alfai.data(), beta.data(), s.data(), &lds, t.data(), &lds, u.data(), &ldu, &tol,
          iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1, 1);
  if (info == 1 || info == 6) return MakeErr(RiccatiError::kSingularPencil);
  if (info >= 2 && info <= 4) return MakeErr(RiccatiError::kSchurFailed);
  if (info != 0) return MakeErr(RiccatiError::kNoStabilizing);

  RiccatiSolution sol;
  sol.X = 0.5 * (x + x.transpose());
  sol.rcond = rcond;
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::complex<double> lambda(alfar[k] / beta[k], alfai[k] / beta[k]);
    sol.closed_loop_poles.push_back(lambda);
    const bool stable = discrete ? std::abs(lambda) < 1.0 : lambda.real() < 0.0;
    if (!stable) return MakeErr(RiccatiError::kNoStabilizing);
  }
  const Eigen::MatrixXd& X = sol.X;
  Eigen::MatrixXd residual;
  if (discrete) {
    const Eigen::MatrixXd cross = N + A.transpose() * X * B;
    residual = A.transpose() * X * A - X - cross * (R + B.transpose() * X * B).ldlt().solve(cross.transpose()) + Q;
  } else {
    const Eigen::MatrixXd cross = N + X * B;
    residual = Q + A.transpose() * X + X * A - cross * R.ldlt().solve(cross.transpose());
  }
  sol.residual = residual.norm() / std::max({1.0, Q.norm(), X.norm()});
  if (!(sol.residual <= tolerance)) return MakeErr(RiccatiError::kResidual);
  return sol;
}

}  // namespace

std::vector<std::complex<double>> SortedEigenvalues(const Eigen::MatrixXd& m) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(m).eigenvalues();
  std::vector<std::complex<double>> out(ev.data(), ev.data() + ev.size());
  std::sort(out.begin(), out.end(), [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return out;
}

const char* RiccatiErrorText(RiccatiError e) noexcept {
  switch (e) {
    case RiccatiError::kDimensions: return "the matrix sizes do not fit";
    case RiccatiError::kNotSymmetric: return "Q or R is not symmetric";
    case RiccatiError::kSingularPencil: return "the Hamiltonian/symplectic pencil is singular (is R positive definite?)";
    case RiccatiError::kSchurFailed: return "the ordered Schur decomposition failed";
    case RiccatiError::kNoStabilizing: return "no stabilising solution (is (A, B) stabilisable and (Q, A) detectable?)";
    case RiccatiError::kResidual: return "the solution does not satisfy the equation to the tolerance";
  }
  return "unknown";
}

Result<RiccatiSolution, RiccatiError> SolveCare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                                const Eigen::MatrixXd& R, const Eigen::MatrixXd& N, double tolerance) {
  return Solve(false, A, B, Q, R, N, tolerance);
}

Result<RiccatiSolution, RiccatiError> SolveDare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                                const Eigen::MatrixXd& R, const Eigen::MatrixXd& N, double tolerance) {
  return Solve(true, A, B, Q, R, N, tolerance);
}

Result<Gain, RiccatiError> Lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                               const Eigen::MatrixXd& N) {
  auto sol = SolveCare(A, B, Q, R, N);
  if (!sol.ok()) return MakeErr(sol.error());
  const Eigen::MatrixXd Nm = N.size() == 0 ? Eigen::MatrixXd::Zero(A.rows(), B.cols()) : N;
  Gain g;
  g.X = sol.value().X;
  g.K = R.ldlt().solve(B.transpose() * g.X + Nm.transpose());
  g.poles = SortedEigenvalues(A - B * g.K);
  return g;
}

Result<Gain, RiccatiError> Dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                const Eigen::MatrixXd& N) {
  auto sol = SolveDare(A, B, Q, R, N);
  if (!sol.ok()) return MakeErr(sol.error());
  const Eigen::MatrixXd Nm = N.size() == 0 ? Eigen::MatrixXd::Zero(A.rows(), B.cols()) : N;
  Gain g;
  g.X = sol.value().X;
  g.K = (R + B.transpose() * g.X * B).ldlt().solve(B.transpose() * g.X * A + Nm.transpose());
  g.poles = SortedEigenvalues(A - B * g.K);
  return g;
}

Result<Gain, RiccatiError> Lqe(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G_in, const Eigen::MatrixXd& C, const Eigen::MatrixXd& W,
                               const Eigen::MatrixXd& V) {
  const Eigen::MatrixXd G = G_in.size() == 0 ? Eigen::MatrixXd::Identity(A.rows(), A.rows()) : G_in;
  if (G.rows() != A.rows() || W.rows() != G.cols() || W.cols() != G.cols() || C.cols() != A.rows() || V.rows() != C.rows()) {
    return MakeErr(RiccatiError::kDimensions);
  }
  auto sol = SolveCare(A.transpose(), C.transpose(), G * W * G.transpose(), V);
  if (!sol.ok()) return MakeErr(sol.error());
  Gain g;
  g.X = sol.value().X;
  g.K = V.ldlt().solve(C * g.X).transpose();  // L = P Cᵀ V⁻¹
  g.poles = SortedEigenvalues(A - g.K * C);
  return g;
}

}  // namespace rotorlab::control
