#pragma once
// rotorlab's answers to the problems of riccati_reference.m, by the names the script prints, so
// that reference_test.cpp can hold them against a fresh Octave run.
#include <map>
#include <string>

#include "rotorlab/control/riccati.hpp"
#include "rotorlab/control/state_space.hpp"

namespace rotorlab::control::reference {

inline std::map<std::string, Eigen::MatrixXd> Compute() {
  auto m = [](int r, int c, std::initializer_list<double> v) {
    Eigen::MatrixXd x(r, c);
    std::copy(v.begin(), v.end(), x.data());
    return x;
  };
  auto diag = [](std::initializer_list<double> d) {
    Eigen::VectorXd v(static_cast<Eigen::Index>(d.size()));
    std::copy(d.begin(), d.end(), v.data());
    return Eigen::MatrixXd(v.asDiagonal());
  };
  const Eigen::MatrixXd Ah = m(3, 3, {0, 0, 0, 1, -0.097579, 0, 0, 1.150081, -2.602811}), Bh = m(3, 1, {0, 0, 2.602811});
  const Eigen::MatrixXd Av = m(3, 3, {0, -1.500930, 0, 1, -0.086450, 0, 0, 0.221841, -0.698324}), Bv = m(3, 1, {0, 0, 0.698324});
  const Eigen::MatrixXd H = m(1, 3, {1, 0, 0}), I3 = Eigen::MatrixXd::Identity(3, 3);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6), B = Eigen::MatrixXd::Zero(6, 2);
  A(0, 2) = 1, A(1, 3) = 1, A(2, 2) = -0.097579, A(2, 4) = 1.150094, A(2, 5) = -0.267918;
  A(3, 1) = -1.499746, A(3, 3) = -0.086450, A(3, 4) = -2.365574, A(3, 5) = 0.221841, A(4, 4) = -2.602811, A(5, 5) = -0.698324;
  B(2, 0) = 0.267918, B(5, 0) = 0.698324, B(3, 1) = 2.365574, B(4, 1) = 2.602811;
  Eigen::MatrixXd H6 = Eigen::MatrixXd::Zero(2, 6);
  H6(0, 0) = H6(1, 1) = 1;

  std::map<std::string, Eigen::MatrixXd> out;
  out["Kh"] = Lqr(Ah, Bh, diag({100, 1, 1}), diag({1})).value().K;
  out["Kv"] = Lqr(Av, Bv, diag({5, 1, 1}), diag({1})).value().K;
  out["Lh"] = Lqe(Ah, {}, H, I3, diag({1})).value().K;
  out["Lv"] = Lqe(Av, {}, H, I3, diag({1})).value().K;
  const auto k6 = Lqr(A, B, diag({100, 5, 1, 1, 1, 1}), Eigen::MatrixXd::Identity(2, 2)).value();
  out["K6"] = k6.K;
  out["X6"] = k6.X;
  out["L6"] = Lqe(A, {}, H6, Eigen::MatrixXd::Identity(6, 6), Eigen::MatrixXd::Identity(2, 2)).value().K;
  const auto ks = Lqr(Av, Bv, diag({5, 1, 1}), diag({2}), m(3, 1, {0.1, 0, 0.2})).value();
  out["Xs"] = ks.X;
  out["Ks"] = ks.K;
  const StateSpace sys{Av, Bv, H, m(1, 1, {0})};
  const StateSpace z = C2dZoh(sys, 0.01), t = C2dTustin(sys, 0.01);
  out["Azoh"] = z.A;
  out["Bzoh"] = z.B;
  out["Atus"] = t.A;
  out["Btus"] = t.B;
  out["Ctus"] = t.C;
  out["Dtus"] = t.D;
  const auto kd = Dlqr(z.A, z.B, diag({5, 1, 1}), diag({1})).value();
  out["Kd"] = kd.K;
  out["Xd"] = kd.X;
  return out;
}

}  // namespace rotorlab::control::reference
