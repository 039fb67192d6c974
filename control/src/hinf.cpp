#include "rotorlab/control/hinf.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <vector>

extern "C" {
// SLICOT (Fortran 77, gfortran convention: arguments by reference, LOGICAL as int, the lengths of
// CHARACTER arguments appended by value). /usr/share/doc/libslicot-dev/doc/SB10FD.html, AB13DD.html.
void sb10fd_(const int* n, const int* m, const int* np, const int* ncon, const int* nmeas, const double* gamma, const double* a, const int* lda,
             const double* b, const int* ldb, const double* c, const int* ldc, const double* d, const int* ldd, double* ak, const int* ldak,
             double* bk, const int* ldbk, double* ck, const int* ldck, double* dk, const int* lddk, double* rcond, const double* tol, int* iwork,
             double* dwork, const int* ldwork, int* bwork, int* info);
void ab13dd_(const char* dico, const char* jobe, const char* equil, const char* jobd, const int* n, const int* m, const int* p, double* fpeak,
             const double* a, const int* lda, const double* e, const int* lde, const double* b, const int* ldb, const double* c, const int* ldc,
             const double* d, const int* ldd, double* gpeak, const double* tol, int* iwork, double* dwork, const int* ldwork,
             std::complex<double>* cwork, const int* lcwork, int* info, size_t, size_t, size_t, size_t);
}

namespace rotorlab::control {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

int AsInt(Index v) { return static_cast<int>(v); }

}  // namespace

const char* HinfErrorText(HinfError e) noexcept {
  switch (e) {
    case HinfError::kRankConditions: return "a rank condition of the H-infinity problem fails (D12, D21 or the j-omega-axis conditions)";
    case HinfError::kNotAdmissible: return "gamma is not admissible (no stabilizing controller with that bound)";
    case HinfError::kNumerical: return "numerical failure in SB10FD (SVD or determinant)";
  }
  return "unknown";
}

GeneralizedPlant MixedSensitivityPlant(const StateSpace& g, const MixedSensitivityWeights& w) {
  const Index n = g.states(), ny = g.outputs(), nu = g.inputs();
  if (g.sample_time_s != 0.0) throw std::invalid_argument("mixed sensitivity: G must be continuous");
  if (ny != nu || ny == 0) throw std::invalid_argument("mixed sensitivity: G must be square (as many inputs as outputs)");
  for (const Eigen::VectorXd* v : {&w.e_ss, &w.omega_b, &w.m_p, &w.w_t}) {
    if (v->size() != ny || (v->array() <= 0.0).any()) throw std::invalid_argument("mixed sensitivity: one positive weight per output expected");
  }
  if (!(w.eps_u > 0 && w.delta > 0 && w.rolloff >= 0)) throw std::invalid_argument("mixed sensitivity: eps_u, delta > 0 and rolloff >= 0 expected");
  const bool strict = w.rolloff > 0;
  const Index per = strict ? 2 : 1;  // W_S states per channel
  const Index nx = n + per * ny;
  const Index nw = 2 * ny, nz = 3 * ny;  // w = [r; d], z = [W_S e; W_T y; eps_u u]
  MatrixXd A = MatrixXd::Zero(nx, nx), B = MatrixXd::Zero(nx, nw + nu), C = MatrixXd::Zero(nz + ny, nx), D = MatrixXd::Zero(nz + ny, nw + nu);
  const MatrixXd Cg = g.C;
  // The plant, driven by u + δ d.
  A.topLeftCorner(n, n) = g.A;
  B.block(0, ny, n, ny) = w.delta * g.B;  // d
  B.block(0, nw, n, nu) = g.B;            // u
  for (Index i = 0; i < ny; ++i) {
    // W_S,i = 1/M + c1/(s + a) with a = ω_B e_ss, c1 = ω_B − a/M; its input is e_i = r_i − (C_g x)_i.
    const double a = w.omega_b(i) * w.e_ss(i), c1 = w.omega_b(i) - a / w.m_p(i), direct = 1.0 / w.m_p(i);
    const Index s1 = n + per * i;
    A(s1, s1) = -a;
    A.block(s1, 0, 1, n) = -Cg.row(i);
    B(s1, i) = 1.0;
    if (strict) {
      // Then ω_h/(s + ω_h): z1_i is its state, driven by the first section's output.
      const double wh = w.rolloff * w.omega_b(i);
      const Index s2 = s1 + 1;
      A(s2, s2) = -wh;
      A(s2, s1) = wh * c1;
      A.block(s2, 0, 1, n) += -wh * direct * Cg.row(i);
      B(s2, i) = wh * direct;
      C(i, s2) = 1.0;
    } else {
      C(i, s1) = c1;
      C.block(i, 0, 1, n) = -direct * Cg.row(i);
      D(i, i) = direct;
    }
    C.block(ny + i, 0, 1, n) = w.w_t(i) * Cg.row(i);  // W_T y
    D(2 * ny + i, nw + i) = w.eps_u;                  // ε_u u
    C.block(nz + i, 0, 1, n) = -Cg.row(i);            // v = r − y
    D(nz + i, i) = 1.0;
  }
  GeneralizedPlant p;
  p.p = StateSpace{A, B, C, D, 0.0};
  p.nw = nw;
  p.nu = nu;
  p.nz = nz;
  p.ny = ny;
  return p;
}

StateSpace LowerLft(const GeneralizedPlant& gp, const StateSpace& k) {
  const StateSpace& p = gp.p;
  const Index n = p.states(), nk = k.states();
  if (k.inputs() != gp.ny || k.outputs() != gp.nu) throw std::invalid_argument("LFT: K must map the ny measurements to the nu controls");
  const MatrixXd B1 = p.B.leftCols(gp.nw), B2 = p.B.rightCols(gp.nu);
  const MatrixXd C1 = p.C.topRows(gp.nz), C2 = p.C.bottomRows(gp.ny);
  const MatrixXd D11 = p.D.topLeftCorner(gp.nz, gp.nw), D12 = p.D.topRightCorner(gp.nz, gp.nu);
  const MatrixXd D21 = p.D.bottomLeftCorner(gp.ny, gp.nw), D22 = p.D.bottomRightCorner(gp.ny, gp.nu);
  // u = CK xK + DK v with v = C2 x + D21 w + D22 u: u = M (DK C2 x + CK xK + DK D21 w), M = (I − DK D22)⁻¹.
  Eigen::FullPivLU<MatrixXd> lu(MatrixXd::Identity(gp.nu, gp.nu) - k.D * D22);
  if (!lu.isInvertible()) throw std::invalid_argument("LFT: I - DK D22 is singular (the loop is not well posed)");
  const MatrixXd Ux = lu.solve(k.D * C2), Uk = lu.solve(k.C), Uw = lu.solve(k.D * D21);
  const MatrixXd Vx = C2 + D22 * Ux, Vk = D22 * Uk, Vw = D21 + D22 * Uw;  // v in terms of x, xK, w
  StateSpace t;
  t.A.resize(n + nk, n + nk);
  t.A << p.A + B2 * Ux, B2 * Uk, k.B * Vx, k.A + k.B * Vk;
  t.B.resize(n + nk, gp.nw);
  t.B << B1 + B2 * Uw, k.B * Vw;
  t.C.resize(gp.nz, n + nk);
  t.C << C1 + D12 * Ux, D12 * Uk;
  t.D = D11 + D12 * Uw;
  return t;
}

double SpectralAbscissa(const MatrixXd& a) {
  if (a.size() == 0) return -std::numeric_limits<double>::infinity();
  return Eigen::EigenSolver<MatrixXd>(a, false).eigenvalues().real().maxCoeff();
}

Result<StateSpace, HinfError> HinfController(const GeneralizedPlant& gp, double gamma) {
  const StateSpace& p = gp.p;
  const int n = AsInt(p.states()), m = AsInt(p.inputs()), np = AsInt(p.outputs()), ncon = AsInt(gp.nu), nmeas = AsInt(gp.ny);
  const int ld = std::max(1, n), ldc = std::max(1, np), ldck = std::max(1, ncon);
  MatrixXd ak(n, n), bk(n, nmeas), ck(ncon, n), dk(ncon, nmeas);
  double rcond[4] = {};
  const double tol = 0.0;  // SLICOT's default sqrt(eps)
  const int q = std::max({m - ncon, ncon, np - nmeas, nmeas});
  // The documented upper bound on the workspace, with room to spare.
  const int ldwork = 2 * q * (3 * q + 2 * n) + std::max({1, (n + q) * (n + q + 6), q * (q + std::max({n, q, 5}) + 1),
                                                          2 * n * (n + 2 * q) + std::max(1, 4 * q * q + std::max(2 * q, 3 * n * n + std::max(2 * n * q, 10 * n * n + 12 * n + 5)) +
                                                                                                q * (3 * n + 3 * q + std::max(2 * n, 4 * q + std::max(n, q))))}) +
                     n * m + np * (n + m) + 1000;
  std::vector<int> iwork(static_cast<size_t>(std::max(2 * std::max({n, m - ncon, np - nmeas, ncon}), n * n) + 1));
  std::vector<double> dwork(static_cast<size_t>(ldwork));
  std::vector<int> bwork(static_cast<size_t>(2 * n + 1));
  int info = 0;
  sb10fd_(&n, &m, &np, &ncon, &nmeas, &gamma, p.A.data(), &ld, p.B.data(), &ld, p.C.data(), &ldc, p.D.data(), &ldc, ak.data(), &ld, bk.data(), &ld,
          ck.data(), &ldck, dk.data(), &ldck, rcond, &tol, iwork.data(), dwork.data(), &ldwork, bwork.data(), &info);
  if (info >= 1 && info <= 4) return MakeErr(HinfError::kRankConditions);
  if (info >= 6 && info <= 8) return MakeErr(HinfError::kNotAdmissible);
  if (info != 0) return MakeErr(HinfError::kNumerical);
  StateSpace k{ak, bk, ck, dk, 0.0};
  // Admissible means internally stable too.
  if (SpectralAbscissa(LowerLft(gp, k).A) >= 0.0) return MakeErr(HinfError::kNotAdmissible);
  return k;
}

HinfNormResult HinfNorm(const StateSpace& t) {
  const int n = AsInt(t.states()), m = AsInt(t.inputs()), p = AsInt(t.outputs());
  const int lda = std::max(1, n), ldc = std::max(1, p), lde = 1;
  double fpeak[2] = {0.0, 1.0}, gpeak[2] = {0.0, 0.0};
  const double tol = 1e-10, e_dummy = 0.0;
  const int ldwork = std::max(100000, 60 * (n + m + p) * (n + m + p));
  const int lcwork = std::max(1, 2 * ((n + m) * (n + p) + 2 * std::min(p, m) + std::max(p, m)));
  std::vector<int> iwork(static_cast<size_t>(std::max(1, n)));
  std::vector<double> dwork(static_cast<size_t>(ldwork));
  std::vector<std::complex<double>> cwork(static_cast<size_t>(lcwork));
  int info = 0;
  ab13dd_("C", "I", "N", "D", &n, &m, &p, fpeak, t.A.data(), &lda, &e_dummy, &lde, t.B.data(), &lda, t.C.data(), &ldc, t.D.data(), &ldc, gpeak, &tol,
          iwork.data(), dwork.data(), &ldwork, cwork.data(), &lcwork, &info, 1, 1, 1, 1);
  if (info != 0) throw std::runtime_error("AB13DD failed (INFO = " + std::to_string(info) + ")");
  HinfNormResult r;
  r.norm = gpeak[1] == 0.0 ? std::numeric_limits<double>::infinity() : gpeak[0];
  r.frequency = fpeak[1] == 0.0 ? std::numeric_limits<double>::infinity() : fpeak[0];
  return r;
}

HinfDesign DesignMixedSensitivity(const GeneralizedPlant& p, double factor, double tolerance) {
  if (!(factor >= 1.0)) throw std::invalid_argument("H-infinity design: the gamma factor must be >= 1");
  double hi = 1.0;
  auto first = HinfController(p, hi);
  while (!first.ok() && first.error() == HinfError::kNotAdmissible && hi < 1e6) first = HinfController(p, hi *= 2.0);
  if (!first.ok()) throw std::runtime_error(std::string("H-infinity design: ") + HinfErrorText(first.error()));
  double lo = 0.0;
  while (hi - lo > tolerance * hi) {
    const double mid = 0.5 * (lo + hi);
    const auto k = HinfController(p, mid);
    if (k.ok()) hi = mid;
    else if (k.error() == HinfError::kNotAdmissible || k.error() == HinfError::kNumerical) lo = mid;
    else throw std::runtime_error(std::string("H-infinity design: ") + HinfErrorText(k.error()));
  }
  HinfDesign d;
  d.gamma_opt = hi;
  d.gamma = factor * hi;
  const auto k = HinfController(p, d.gamma);
  if (!k.ok()) throw std::runtime_error(std::string("H-infinity design at gamma = factor * gamma_opt: ") + HinfErrorText(k.error()));
  d.k = k.value();
  const StateSpace t = LowerLft(p, d.k);
  d.closed_loop_abscissa = SpectralAbscissa(t.A);
  d.closed_loop_norm = HinfNorm(t).norm;
  return d;
}

MatrixXd DcGain(const StateSpace& g) {
  // Slow modes (the W_S pole at ω_B e_ss ≈ 2.5e-5 rad/s next to 50 rad/s) make A badly scaled, not
  // singular: judge the solve by its residual rather than by a pivot threshold.
  Eigen::FullPivLU<MatrixXd> lu(g.A);
  lu.setThreshold(1e-300);
  const MatrixXd x = lu.solve(g.B);
  const double residual = (g.A * x - g.B).norm(), scale = g.A.norm() * x.norm() + g.B.norm();
  if (lu.rank() < g.A.rows() || !x.allFinite() || residual > 1e-8 * scale) {
    throw std::invalid_argument("DC gain: A is singular (a pure integrator)");
  }
  return g.D - g.C * x;
}

}  // namespace rotorlab::control
