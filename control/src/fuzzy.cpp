#include "rotorlab/control/fuzzy.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace rotorlab::control {
namespace {

double Triangle(double x, double center, double half_width) noexcept { return std::max(0.0, 1.0 - std::abs(x - center) / half_width); }

double Clip(double x) noexcept { return std::clamp(std::isfinite(x) ? x : 0.0, -1.0, 1.0); }

/// The centroid of a triangular set clipped to [−1, 1], exactly: the MF is linear between its
/// breakpoints, so each segment integrates in closed form.
double ClippedCentroid(double center, double half_width) {
  std::array<double, 5> x{-1.0, center - half_width, center, center + half_width, 1.0};
  std::sort(x.begin(), x.end());
  double area = 0.0, moment = 0.0;
  for (size_t i = 0; i + 1 < x.size(); ++i) {
    const double x0 = std::clamp(x[i], -1.0, 1.0), x1 = std::clamp(x[i + 1], -1.0, 1.0);
    if (x1 <= x0) continue;
    const double m0 = Triangle(x0, center, half_width), m1 = Triangle(x1, center, half_width);
    area += 0.5 * (x1 - x0) * (m0 + m1);
    moment += (x1 - x0) / 6.0 * (m0 * (2.0 * x0 + x1) + m1 * (x0 + 2.0 * x1));
  }
  if (area <= 0.0) throw std::invalid_argument("fuzzy: an output set has no area on [-1, 1]");
  return moment / area;
}

/// The index k of the last consequent with y[k] ≤ value (0 if none): the switch point.
size_t SwitchPoint(std::span<const double> y, double value) noexcept {
  size_t k = 0;
  while (k + 1 < y.size() && y[k + 1] <= value) ++k;
  return k;
}

/// The switched weights' mean: `first` up to and including k, `second` after it.
double SwitchedMean(std::span<const double> y, std::span<const double> first, std::span<const double> second, ptrdiff_t k) noexcept {
  double num = 0.0, den = 0.0;
  for (size_t p = 0; p < y.size(); ++p) {
    const double w = static_cast<ptrdiff_t>(p) <= k ? first[p] : second[p];
    num += w * y[p];
    den += w;
  }
  return den > 0.0 ? num / den : std::numeric_limits<double>::quiet_NaN();
}

/// One end by KM: left uses the upper firing up to the switch point, right the lower.
double KmEnd(std::span<const double> y, std::span<const double> lower, std::span<const double> upper, bool left, int* iterations) noexcept {
  const size_t n = y.size();
  double num = 0.0, den = 0.0;
  for (size_t p = 0; p < n; ++p) {
    num += 0.5 * (lower[p] + upper[p]) * y[p];
    den += 0.5 * (lower[p] + upper[p]);
  }
  double value = num / den;  // den > 0: the caller checked Σ upper > 0
  ptrdiff_t k_prev = -2;
  for (size_t it = 0; it <= n; ++it) {
    const auto k = static_cast<ptrdiff_t>(SwitchPoint(y, value));
    ++*iterations;
    if (k == k_prev) break;  // the same switch point gives the same mean: converged
    const double next = left ? SwitchedMean(y, upper, lower, k) : SwitchedMean(y, lower, upper, k);
    if (std::isfinite(next)) value = next;
    k_prev = k;
  }
  return value;
}

/// One end by EKM (Wu & Mendel 2009): incremental sums from a good first switch point.
double EkmEnd(std::span<const double> y, std::span<const double> lower, std::span<const double> upper, bool left, int* iterations) noexcept {
  const size_t n = y.size();
  // The first-set weights are upper (left) or lower (right) up to k.
  std::span<const double> first = left ? upper : lower, second = left ? lower : upper;
  const double start = left ? static_cast<double>(n) / 2.4 : static_cast<double>(n) / 1.7;
  auto k = static_cast<ptrdiff_t>(std::clamp(std::lround(start) - 1, 0L, static_cast<long>(n) - 1));
  double a = 0.0, b = 0.0;
  for (size_t p = 0; p < n; ++p) {
    const double w = static_cast<ptrdiff_t>(p) <= k ? first[p] : second[p];
    a += w * y[p];
    b += w;
  }
  if (b <= 0.0) return KmEnd(y, lower, upper, left, iterations);
  double value = a / b;
  for (size_t it = 0; it <= n; ++it) {
    ++*iterations;
    const auto k_next = static_cast<ptrdiff_t>(SwitchPoint(y, value));
    if (k_next == k) break;
    // Points between the two switch points change from one weight set to the other.
    const double sign = k_next > k ? 1.0 : -1.0;
    for (ptrdiff_t p = std::min(k, k_next) + 1; p <= std::max(k, k_next); ++p) {
      const double d = first[static_cast<size_t>(p)] - second[static_cast<size_t>(p)];
      a += sign * d * y[static_cast<size_t>(p)];
      b += sign * d;
    }
    k = k_next;
    if (b <= 0.0) return KmEnd(y, lower, upper, left, iterations);
    value = a / b;
  }
  return value;
}

bool NoFiring(std::span<const double> upper) noexcept {
  return std::accumulate(upper.begin(), upper.end(), 0.0) <= 0.0;
}

}  // namespace

FuzzyRuleTable ThesisRuleTable() noexcept {
  // Table 5.1 as printed, rows ė = PL, PS, Z, NS, NL (top to bottom), columns e = NL … PL; stored
  // with rows in term order (NL first).
  constexpr uint8_t NL = 0, NS = 1, Z = 2, PS = 3, PL = 4;
  FuzzyRuleTable t{};
  t[PL] = {Z, PL, PL, PL, PL};
  t[PS] = {NS, Z, PS, PS, PL};
  t[Z] = {NL, NS, Z, PS, PL};
  t[NS] = {NL, NS, NS, Z, PS};
  t[NL] = {NL, NL, NL, NL, Z};
  return t;
}

namespace {

/// Both ends by one of the end algorithms; [0, 0] when no rule fires.
template <double (*End)(std::span<const double>, std::span<const double>, std::span<const double>, bool, int*) noexcept>
TypeReducedInterval BothEnds(std::span<const double> y, std::span<const double> lower, std::span<const double> upper) noexcept {
  TypeReducedInterval out;
  if (y.empty() || NoFiring(upper)) return out;
  out.left = End(y, lower, upper, true, &out.iterations);
  out.right = End(y, lower, upper, false, &out.iterations);
  return out;
}

}  // namespace

TypeReducedInterval KarnikMendel(std::span<const double> y, std::span<const double> lower, std::span<const double> upper) noexcept {
  return BothEnds<KmEnd>(y, lower, upper);
}

TypeReducedInterval EnhancedKarnikMendel(std::span<const double> y, std::span<const double> lower, std::span<const double> upper) noexcept {
  return BothEnds<EkmEnd>(y, lower, upper);
}

TypeReducedInterval BruteForceTypeReduction(std::span<const double> y, std::span<const double> lower, std::span<const double> upper) noexcept {
  TypeReducedInterval out;
  if (y.empty() || NoFiring(upper)) return out;
  out.left = std::numeric_limits<double>::infinity();
  out.right = -std::numeric_limits<double>::infinity();
  for (ptrdiff_t k = -1; k < static_cast<ptrdiff_t>(y.size()); ++k) {
    const double l = SwitchedMean(y, upper, lower, k), r = SwitchedMean(y, lower, upper, k);
    if (std::isfinite(l)) out.left = std::min(out.left, l);
    if (std::isfinite(r)) out.right = std::max(out.right, r);
    ++out.iterations;
  }
  return out;
}

Type1Flc::Type1Flc(const FuzzyPartition& partition, const FuzzyRuleTable& rules, size_t grid_points)
    : partition_(partition), rules_(rules), grid_points_(grid_points) {
  if (grid_points < 3 || grid_points > kMaxGrid) throw std::invalid_argument("fuzzy: grid_points must be 3.." + std::to_string(kMaxGrid));
  if (!(partition.half_width > 0.0)) throw std::invalid_argument("fuzzy: half_width must be > 0");
  for (const auto& row : rules) {
    for (uint8_t c : row) {
      if (c >= kFuzzyTerms) throw std::invalid_argument("fuzzy: a rule consequent outside NL..PL");
    }
  }
  for (size_t k = 0; k < grid_points; ++k) {
    grid_[k] = -1.0 + 2.0 * static_cast<double>(k) / static_cast<double>(grid_points - 1);
    for (size_t t = 0; t < kFuzzyTerms; ++t) output_mf_[t][k] = Triangle(grid_[k], partition.centers[t], partition.half_width);
  }
}

std::array<double, kFuzzyTerms> Type1Flc::Memberships(double x) const noexcept {
  x = Clip(x);
  std::array<double, kFuzzyTerms> mu{};
  for (size_t t = 0; t < kFuzzyTerms; ++t) mu[t] = Triangle(x, partition_.centers[t], partition_.half_width);
  return mu;
}

double Type1Flc::Evaluate(double e, double de) const noexcept {
  const std::array<double, kFuzzyTerms> mu_e = Memberships(e), mu_de = Memberships(de);
  std::array<double, kFuzzyTerms> fired{};
  // max over rules of min(firing, μ_C(y)) = max over output terms of min(strongest firing, μ_term(y)).
  for (size_t d = 0; d < kFuzzyTerms; ++d) {
    for (size_t i = 0; i < kFuzzyTerms; ++i) {
      const uint8_t c = rules_[d][i];
      fired[c] = std::max(fired[c], std::min(mu_de[d], mu_e[i]));
    }
  }
  double num = 0.0, den = 0.0;
  for (size_t k = 0; k < grid_points_; ++k) {
    double m = 0.0;
    for (size_t t = 0; t < kFuzzyTerms; ++t) m = std::max(m, std::min(fired[t], output_mf_[t][k]));
    num += m * grid_[k];
    den += m;
  }
  return den > 0.0 ? num / den : 0.0;
}

IntervalType2Flc::IntervalType2Flc(const FuzzyPartition& partition, const FuzzyRuleTable& rules, double footprint, TypeReduction reduction)
    : partition_(partition),
      upper_half_width_(partition.half_width * (1.0 + footprint)),
      lower_half_width_(partition.half_width * (1.0 - footprint)),
      reduction_(reduction) {
  if (!(footprint >= 0.0 && footprint < 1.0)) throw std::invalid_argument("fuzzy: footprint must be in [0, 1)");
  if (!(partition.half_width > 0.0)) throw std::invalid_argument("fuzzy: half_width must be > 0");
  struct Rule {
    double y;
    uint8_t e, de;
  };
  std::array<Rule, kFuzzyRules> all{};
  std::array<double, kFuzzyTerms> centroid{};
  for (size_t t = 0; t < kFuzzyTerms; ++t) centroid[t] = ClippedCentroid(partition.centers[t], partition.half_width);
  size_t n = 0;
  for (uint8_t d = 0; d < kFuzzyTerms; ++d) {
    for (uint8_t i = 0; i < kFuzzyTerms; ++i) {
      if (rules[d][i] >= kFuzzyTerms) throw std::invalid_argument("fuzzy: a rule consequent outside NL..PL");
      all[n++] = {centroid[rules[d][i]], i, d};
    }
  }
  // By consequent, rules of equal consequent in table order (row, then column): the order a stable
  // sort would keep. std::stable_sort is avoided: libstdc++ 12's uses get_temporary_buffer, which
  // clang 19 flags as deprecated.
  std::sort(all.begin(), all.end(), [](const Rule& a, const Rule& b) { return a.y != b.y ? a.y < b.y : a.de != b.de ? a.de < b.de : a.e < b.e; });
  for (size_t q = 0; q < kFuzzyRules; ++q) {
    y_sorted_[q] = all[q].y;
    rule_e_[q] = all[q].e;
    rule_de_[q] = all[q].de;
  }
}

void IntervalType2Flc::Memberships(double x, std::array<double, kFuzzyTerms>& lower, std::array<double, kFuzzyTerms>& upper) const noexcept {
  x = Clip(x);
  for (size_t t = 0; t < kFuzzyTerms; ++t) {
    upper[t] = Triangle(x, partition_.centers[t], upper_half_width_);
    lower[t] = Triangle(x, partition_.centers[t], lower_half_width_);
  }
}

void IntervalType2Flc::Fire(double e, double de, std::array<double, kFuzzyRules>& lower, std::array<double, kFuzzyRules>& upper) const noexcept {
  std::array<double, kFuzzyTerms> up_e{}, up_de{}, lo_e{}, lo_de{};
  Memberships(e, lo_e, up_e);
  Memberships(de, lo_de, up_de);
  for (size_t q = 0; q < kFuzzyRules; ++q) {
    upper[q] = std::min(up_e[rule_e_[q]], up_de[rule_de_[q]]);
    lower[q] = std::min(lo_e[rule_e_[q]], lo_de[rule_de_[q]]);
  }
}

IntervalType2Flc::Output IntervalType2Flc::Evaluate(double e, double de) const noexcept {
  std::array<double, kFuzzyRules> lower{}, upper{};
  Fire(e, de, lower, upper);
  Output out;
  out.interval = reduction_ == TypeReduction::kKarnikMendel ? KarnikMendel(y_sorted_, lower, upper) : EnhancedKarnikMendel(y_sorted_, lower, upper);
  out.y = 0.5 * (out.interval.left + out.interval.right);
  return out;
}

}  // namespace rotorlab::control
