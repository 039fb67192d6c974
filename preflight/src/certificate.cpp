#include "certificate.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

namespace rotorlab::preflight {
namespace {

using Eigen::MatrixXd;
using Complex = std::complex<double>;

// The closed loop with plant input `broken` cut (−1: none): input v into that plant input,
// output w = the controller's command for it. States [x; ξ].
struct Loop {
  MatrixXd A, B, C, D;
};

Loop Close(const control::StateSpace& p, const control::StateSpace& k, int broken) {
  const Eigen::Index np = p.states(), nk = k.states(), nu = p.inputs();
  // y = Cp x (+ Dp u; the plants here have Dp = 0, which the algebraic loop below assumes).
  if (p.D.norm() > 0.0) throw std::invalid_argument("the plant has a direct feedthrough; the certificate assumes D = 0");
  // u_c = Ck ξ + Dk Cp x: the controller's command; the plant takes u = S u_c + e_i v.
  MatrixXd S = MatrixXd::Identity(nu, nu);
  if (broken >= 0) S(broken, broken) = 0.0;
  const MatrixXd Uc_x = k.D * p.C, Uc_xi = k.C;
  Loop l;
  l.A.resize(np + nk, np + nk);
  l.A << p.A + p.B * S * Uc_x, p.B * S * Uc_xi, k.B * p.C, k.A;
  l.B = MatrixXd::Zero(np + nk, 1);
  l.C = MatrixXd::Zero(1, np + nk);
  l.D = MatrixXd::Zero(1, 1);
  if (broken >= 0) {
    l.B.topRows(np) = p.B.col(broken);
    l.C.leftCols(np) = Uc_x.row(broken);
    l.C.rightCols(nk) = Uc_xi.row(broken);
  }
  return l;
}

Complex Response(const Loop& l, Complex z) {
  const Eigen::Index n = l.A.rows();
  const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - l.A.cast<Complex>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(l.B.cast<Complex>());
  return (l.C.cast<Complex>() * x)(0) + l.D(0, 0);
}

// Margins of L = −w/v (the negative-feedback loop gain), on a log grid up to Nyquist. Of several
// phase crossovers the gain margin is the one nearest 0 dB: negative when the loop is stable only
// above a gain (an integrator's low-frequency crossing), the factor it may lose. Likewise the
// phase margin is the smallest |arg L + 180°| over the gain crossovers (a resonance crosses
// 0 dB more than once), signed: the phase lag (or lead, negative) that reaches −1.
LoopMargins Margins(const Loop& l, double period_s, const std::string& name) {
  LoopMargins m;
  m.input = name;
  m.gain_margin_infinite = m.phase_margin_infinite = true;
  const double nyquist = std::numbers::pi / period_s;
  constexpr int kPoints = 4000;
  double prev_mag = 0.0, prev_phase = 0.0, prev_w = 0.0;
  double unwrap = 0.0, last_raw = 0.0;
  for (int i = 0; i <= kPoints; ++i) {
    const double w = nyquist * std::pow(10.0, -5.0 + 5.0 * i / kPoints);
    const Complex L = -Response(l, std::polar(1.0, w * period_s));
    const double raw = std::arg(L);
    if (i > 0) {
      double d = raw - last_raw;
      while (d > std::numbers::pi) d -= 2 * std::numbers::pi;
      while (d < -std::numbers::pi) d += 2 * std::numbers::pi;
      unwrap += d;
    } else {
      unwrap = raw;
    }
    last_raw = raw;
    const double mag = std::abs(L), phase_deg = unwrap * 180.0 / std::numbers::pi;
    if (i > 0) {
      // Gain crossover: |L| through 1.
      if ((prev_mag - 1.0) * (mag - 1.0) <= 0.0 && prev_mag != mag) {
        const double a = (1.0 - prev_mag) / (mag - prev_mag);
        double ph = prev_phase + a * (phase_deg - prev_phase);
        double pm = std::fmod(ph + 180.0, 360.0);
        if (pm > 180.0) pm -= 360.0;
        if (pm < -180.0) pm += 360.0;
        if (m.phase_margin_infinite || std::abs(pm) < std::abs(m.phase_margin_deg)) m.phase_margin_deg = pm;
        m.phase_margin_infinite = false;
      }
      // Phase crossover: the phase through −180° (mod 360°).
      const double k0 = std::floor((prev_phase + 180.0) / 360.0), k1 = std::floor((phase_deg + 180.0) / 360.0);
      if (k0 != k1) {
        const double target = 360.0 * std::max(k0, k1) - 180.0;
        const double a = (target - prev_phase) / (phase_deg - prev_phase);
        const double mg = prev_mag + a * (mag - prev_mag);
        if (mg > 0.0) {
          const double gm = -20.0 * std::log10(mg);
          if (m.gain_margin_infinite || std::abs(gm) < std::abs(m.gain_margin_db)) m.gain_margin_db = gm;
          m.gain_margin_infinite = false;
        }
      }
    }
    prev_mag = mag;
    prev_phase = phase_deg;
    prev_w = w;
  }
  (void)prev_w;
  // At Nyquist the response is real: a negative L there is a phase crossover the grid ends on.
  const double at_nyquist = std::remainder(prev_phase + 180.0, 360.0);
  if (std::abs(at_nyquist) < 1e-3 && prev_mag > 0.0) {
    const double gm = -20.0 * std::log10(prev_mag);
    if (m.gain_margin_infinite || std::abs(gm) < std::abs(m.gain_margin_db)) m.gain_margin_db = gm;
    m.gain_margin_infinite = false;
  }
  return m;
}

}  // namespace

std::vector<size_t> HankelLags(size_t markov_length) {
  // Up to 60 lags: the first 20 one by one (fast dynamics), the rest spaced geometrically to the
  // longest the sequence allows (slow ones: an integrator, a slow filter). A window of 0.12 s at
  // 1 kHz would see an integrator only as a weak constant, identified badly (docs/sdk.md).
  constexpr size_t kLags = 60, kDense = 20;
  if (markov_length < 4) throw std::invalid_argument("too few Markov parameters");
  const size_t longest = (markov_length - 2) / 2 - 1;  // H1 needs h[2·longest + 2]
  std::vector<size_t> lags;
  for (size_t i = 0; i < std::min(kDense, longest + 1); ++i) lags.push_back(i);
  if (longest + 1 <= kLags) {
    for (size_t i = lags.size(); i <= longest; ++i) lags.push_back(i);
    return lags;
  }
  const double first = static_cast<double>(kDense), ratio = std::pow(static_cast<double>(longest) / first, 1.0 / static_cast<double>(kLags - kDense - 1));
  for (size_t i = 0; i < kLags - kDense; ++i) {
    const auto lag = static_cast<size_t>(std::llround(first * std::pow(ratio, static_cast<double>(i))));
    if (lag > lags.back() && lag <= longest) lags.push_back(lag);
  }
  return lags;
}

control::StateSpace Realize(const std::vector<MatrixXd>& markov, double sample_time_s, double relative_tolerance) {
  // ERA on a Hankel matrix of chosen lags: H0(i, j) = h[r_i + r_j + 1] = C A^(r_i) · A^(r_j) B, so
  // H0 = O·K and H1(i, j) = h[r_i + r_j + 2] = O·A·K for any lags, and A = S^(-1/2) Uᵀ H1 V S^(-1/2)
  // as with consecutive ones; lag 0 first makes K's first block B and O's first block C.
  const std::vector<size_t> lags = HankelLags(markov.size());
  const Eigen::Index nu = markov[0].rows(), ny = markov[0].cols();
  const auto blocks = static_cast<Eigen::Index>(lags.size());
  MatrixXd H0(blocks * nu, blocks * ny), H1(blocks * nu, blocks * ny);
  for (Eigen::Index i = 0; i < blocks; ++i) {
    for (Eigen::Index j = 0; j < blocks; ++j) {
      const size_t lag = lags[static_cast<size_t>(i)] + lags[static_cast<size_t>(j)];
      H0.block(i * nu, j * ny, nu, ny) = markov[lag + 1];
      H1.block(i * nu, j * ny, nu, ny) = markov[lag + 2];
    }
  }
  const Eigen::JacobiSVD<MatrixXd> svd(H0, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::Index n = 0;
  // The order: the singular values above the tolerance that also stand three decades out of the
  // data's noise. The Markov parameters are differences of two runs of the controller, so
  // rounding leaves a floor (the median of the smaller half of the values); a mode near it is not
  // identified but invented, and may come out as a pole outside the unit circle that the
  // controller does not have (seen on the shipped T-A LQG: seven clean values, then a floor at
  // 1e-8 that the tolerance alone let in).
  if (s.size() > 0 && s(0) > 0.0) {
    constexpr double kAboveFloor = 1e3;
    std::vector<double> smaller(s.data() + s.size() / 2, s.data() + s.size());
    std::nth_element(smaller.begin(), smaller.begin() + static_cast<std::ptrdiff_t>(smaller.size() / 2), smaller.end());
    const double floor = smaller[smaller.size() / 2];
    const double threshold = std::max(relative_tolerance * s(0), kAboveFloor * floor);
    while (n < s.size() && s(n) > threshold) ++n;
  }
  control::StateSpace k;
  k.sample_time_s = sample_time_s;
  k.D = markov[0];
  if (n == 0) {  // a static gain
    k.A = MatrixXd::Zero(0, 0);
    k.B = MatrixXd::Zero(0, ny);
    k.C = MatrixXd::Zero(nu, 0);
    return k;
  }
  const Eigen::VectorXd root = s.head(n).cwiseSqrt(), inv_root = root.cwiseInverse();
  const MatrixXd U = svd.matrixU().leftCols(n), V = svd.matrixV().leftCols(n);
  k.A = inv_root.asDiagonal() * U.transpose() * H1 * V * inv_root.asDiagonal();
  const MatrixXd observability = U * root.asDiagonal(), controllability = root.asDiagonal() * V.transpose();
  k.B = controllability.leftCols(ny);
  k.C = observability.topRows(nu);
  return k;
}

Certificate Certify(const control::StateSpace& plant, const std::vector<MatrixXd>& markov, const std::vector<std::string>& input_names) {
  if (markov.empty() || markov[0].rows() != plant.inputs() || markov[0].cols() != plant.outputs()) {
    throw std::invalid_argument("the controller's responses do not match the plant's inputs and outputs");
  }
  const control::StateSpace k = Realize(markov, plant.sample_time_s);
  Certificate c;
  c.controller_order = static_cast<uint32_t>(k.states());
  const Loop closed = Close(plant, k, -1);
  const Eigen::VectorXcd poles = closed.A.eigenvalues();
  for (Eigen::Index i = 0; i < poles.size(); ++i) c.spectral_radius = std::max(c.spectral_radius, std::abs(poles(i)));
  for (Eigen::Index i = 0; i < plant.inputs(); ++i) {
    c.margins.push_back(Margins(Close(plant, k, static_cast<int>(i)), plant.sample_time_s, input_names[static_cast<size_t>(i)]));
  }
  return c;
}

}  // namespace rotorlab::preflight
