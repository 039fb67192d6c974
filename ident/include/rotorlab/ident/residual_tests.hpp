#pragma once
// The figures of a model's fit (docs/identification.md), on sequences sampled at one rate:
//   NRMSE fit [%]   100 (1 − ‖y − ŷ‖ / ‖y − mean(y)‖), as MATLAB's `compare` reports it
//   whiteness       the residual's normalized autocorrelation r(τ), τ = 1 … M, against the 99 %
//                   bound 2.58/√N of a white sequence, and Ljung–Box's Q against χ²_M's 99 % point
//   independence    the normalized cross-correlation of residual and input, τ = −M … M, against
//                   the same bound (an input the model has not explained leaves a correlation)
// Not realtime-safe (configuration-time tools).

#include <cstddef>
#include <vector>

namespace rotorlab::ident {

/// NRMSE fit [%]; −inf… 100 (a fit no better than the mean is 0). Needs equal lengths ≥ 2.
double FitPercent(const std::vector<double>& measured, const std::vector<double>& simulated);

struct CorrelationTest {
  std::vector<double> r;  ///< r(τ) for the lags tested (autocorrelation: 1 … M; cross: −M … M)
  double bound = 0.0;     ///< 2.58/√N: a white residual stays inside it 99 % of the time
  double max_abs = 0.0;
  size_t outside = 0;     ///< lags with |r| > bound
  bool passed = false;    ///< at most 5 % of the lags outside, rounded up (2 of 25, 3 of 51), and
                          ///< none beyond 4/√N: a white residual passes 99.8 % of the time
};

/// r(τ) = Σ e_k e_{k+τ} / Σ e_k², τ = 1 … max_lag (mean removed first).
CorrelationTest Whiteness(const std::vector<double>& residual, size_t max_lag);
/// r(τ) = Σ e_{k+τ} u_k / √(Σ e² Σ u²), τ = −max_lag … max_lag (means removed first).
CorrelationTest CrossCorrelation(const std::vector<double>& residual, const std::vector<double>& input, size_t max_lag);

struct LjungBox {
  double q = 0.0;          ///< N (N + 2) Σ r(τ)² / (N − τ)
  double threshold = 0.0;  ///< χ²_M at 99 % (Wilson–Hilferty)
  bool passed = false;     ///< q below it
};
LjungBox LjungBoxTest(const std::vector<double>& residual, size_t max_lag);

}  // namespace rotorlab::ident
