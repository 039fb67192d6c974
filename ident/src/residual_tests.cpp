#include "rotorlab/ident/residual_tests.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rotorlab::ident {
namespace {

constexpr double kWhite99 = 2.5758293035489;  // the standard normal's 99.5 % point: a two-sided 99 % bound

std::vector<double> Centered(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  std::vector<double> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) out[i] = v[i] - mean;
  return out;
}

void Summarize(CorrelationTest& t, size_t n) {
  t.bound = kWhite99 / std::sqrt(static_cast<double>(n));
  for (double r : t.r) {
    t.max_abs = std::max(t.max_abs, std::abs(r));
    t.outside += std::abs(r) > t.bound ? 1 : 0;
  }
  // A few lags just outside happen to white sequences; one far outside (4σ) does not.
  t.passed = t.outside <= (t.r.size() + 19) / 20 && t.max_abs <= 4.0 / std::sqrt(static_cast<double>(n));
}

}  // namespace

double FitPercent(const std::vector<double>& measured, const std::vector<double>& simulated) {
  if (measured.size() != simulated.size() || measured.size() < 2) throw std::invalid_argument("fit: measured and simulated need equal lengths >= 2");
  const std::vector<double> centered = Centered(measured);
  double err = 0.0, spread = 0.0;
  for (size_t i = 0; i < measured.size(); ++i) {
    err += (measured[i] - simulated[i]) * (measured[i] - simulated[i]);
    spread += centered[i] * centered[i];
  }
  if (spread == 0.0) return err == 0.0 ? 100.0 : -std::numeric_limits<double>::infinity();
  return 100.0 * (1.0 - std::sqrt(err / spread));
}

CorrelationTest Whiteness(const std::vector<double>& residual, size_t max_lag) {
  if (residual.size() <= max_lag + 1) throw std::invalid_argument("whiteness: fewer samples than lags");
  const std::vector<double> e = Centered(residual);
  double energy = 0.0;
  for (double x : e) energy += x * x;
  CorrelationTest t;
  for (size_t lag = 1; lag <= max_lag; ++lag) {
    double sum = 0.0;
    for (size_t k = 0; k + lag < e.size(); ++k) sum += e[k] * e[k + lag];
    t.r.push_back(energy > 0.0 ? sum / energy : 0.0);
  }
  Summarize(t, e.size());
  return t;
}

CorrelationTest CrossCorrelation(const std::vector<double>& residual, const std::vector<double>& input, size_t max_lag) {
  if (residual.size() != input.size() || residual.size() <= max_lag + 1) throw std::invalid_argument("cross-correlation: unequal lengths or too few samples");
  const std::vector<double> e = Centered(residual), u = Centered(input);
  double ee = 0.0, uu = 0.0;
  for (size_t k = 0; k < e.size(); ++k) {
    ee += e[k] * e[k];
    uu += u[k] * u[k];
  }
  const double norm = std::sqrt(ee * uu);
  CorrelationTest t;
  const auto n = static_cast<long>(e.size()), m = static_cast<long>(max_lag);
  for (long lag = -m; lag <= m; ++lag) {
    double sum = 0.0;
    for (long k = std::max(0L, -lag); k < n && k + lag < n; ++k) sum += e[static_cast<size_t>(k + lag)] * u[static_cast<size_t>(k)];
    t.r.push_back(norm > 0.0 ? sum / norm : 0.0);
  }
  Summarize(t, e.size());
  return t;
}

LjungBox LjungBoxTest(const std::vector<double>& residual, size_t max_lag) {
  const CorrelationTest w = Whiteness(residual, max_lag);
  const auto n = static_cast<double>(residual.size());
  LjungBox lb;
  for (size_t lag = 1; lag <= max_lag; ++lag) lb.q += w.r[lag - 1] * w.r[lag - 1] / (n - static_cast<double>(lag));
  lb.q *= n * (n + 2.0);
  // χ²_M's 99 % point by Wilson–Hilferty: M (1 − 2/(9M) + z √(2/(9M)))³, z = 2.326.
  const auto m = static_cast<double>(max_lag);
  const double a = 2.0 / (9.0 * m);
  lb.threshold = m * std::pow(1.0 - a + 2.3263478740408408 * std::sqrt(a), 3.0);
  lb.passed = lb.q < lb.threshold;
  return lb;
}

}  // namespace rotorlab::ident
