#pragma once
// Fuzzy logic controllers of thesis ch. 5 (docs/models.md §4.3): two inputs (normalized error and its
// derivative, each in [−1, 1]), five linguistic terms NL NS Z PS PL per input, a 5×5 rule table
// (Table 5.1 by default), min for AND.
//   Type1Flc: Mamdani inference, max aggregation of the clipped output sets, centroid (COA) on a grid.
//   IntervalType2Flc: upper and lower triangular MFs (half-widths 0.5(1 ± δ), δ the footprint),
//     firing intervals, crisp consequents at the T1 output sets' centroids, center-of-sets type
//     reduction by Karnik–Mendel or Enhanced KM, and the average of the interval's ends.
// Construction is configuration time (not realtime-safe); Evaluate and the type reductions are
// realtime-safe: fixed-size arrays, no allocation, bounded iterations.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace rotorlab::control {

inline constexpr size_t kFuzzyTerms = 5;  ///< NL, NS, Z, PS, PL
inline constexpr size_t kFuzzyRules = kFuzzyTerms * kFuzzyTerms;

/// Triangular MFs on [−1, 1]: μ_k(x) = max(0, 1 − |x − c_k| / half_width).
struct FuzzyPartition {
  std::array<double, kFuzzyTerms> centers{-1.0, -0.5, 0.0, 0.5, 1.0};
  double half_width = 0.5;
};

/// rules[de][e]: the consequent term (0 = NL … 4 = PL) of "IF e is E AND ė is DE", with the term
/// indices of e and ė in the same order (0 = NL … 4 = PL).
using FuzzyRuleTable = std::array<std::array<uint8_t, kFuzzyTerms>, kFuzzyTerms>;

/// Thesis Table 5.1 (docs/models.md §4.3). Realtime-safe.
FuzzyRuleTable ThesisRuleTable() noexcept;

/// A type-reduced interval [left, right] and the iterations it took (both ends together).
struct TypeReducedInterval {
  double left = 0.0;
  double right = 0.0;
  int iterations = 0;
};

/// Center-of-sets type reduction of N crisp consequents `y` (sorted ascending) with firing
/// intervals [lower, upper]. All three return the same interval (to rounding): KM iterates from
/// the mid firing levels (docs/models.md §4.3); EKM (Wu & Mendel 2009) starts at the switch points
/// N/2.4 and N/1.7 and updates its sums incrementally; the brute force tries every switch point
/// (O(N²), the reference for tests). If Σ upper = 0 the interval is [0, 0]. Realtime-safe.
TypeReducedInterval KarnikMendel(std::span<const double> y, std::span<const double> lower, std::span<const double> upper) noexcept;
TypeReducedInterval EnhancedKarnikMendel(std::span<const double> y, std::span<const double> lower, std::span<const double> upper) noexcept;
TypeReducedInterval BruteForceTypeReduction(std::span<const double> y, std::span<const double> lower, std::span<const double> upper) noexcept;

enum class TypeReduction : uint8_t { kKarnikMendel, kEnhancedKarnikMendel };

class Type1Flc {
 public:
  /// @param grid_points COA resolution on [−1, 1] (the thesis' 201). @throws std::invalid_argument.
  Type1Flc(const FuzzyPartition& partition, const FuzzyRuleTable& rules, size_t grid_points = 201);
  /// The crisp output for normalized e, ė (clipped to [−1, 1]). Realtime-safe.
  [[nodiscard]] double Evaluate(double e, double de) const noexcept;
  /// μ of the five input terms at normalized x, as Evaluate fuzzifies e and ė (the design report's
  /// membership plot). Realtime-safe.
  [[nodiscard]] std::array<double, kFuzzyTerms> Memberships(double x) const noexcept;

 private:
  static constexpr size_t kMaxGrid = 1001;
  FuzzyPartition partition_;
  FuzzyRuleTable rules_;
  size_t grid_points_;
  std::array<double, kMaxGrid> grid_{};
  std::array<std::array<double, kMaxGrid>, kFuzzyTerms> output_mf_{};  // μ of each output term on the grid
};

class IntervalType2Flc {
 public:
  struct Output {
    double y = 0.0;  ///< (left + right) / 2
    TypeReducedInterval interval;
  };
  /// @param footprint δ in [0, 1): upper half-width 0.5(1 + δ), lower 0.5(1 − δ) (scaled with the
  /// partition's half-width). @throws std::invalid_argument.
  IntervalType2Flc(const FuzzyPartition& partition, const FuzzyRuleTable& rules, double footprint, TypeReduction reduction);
  /// Realtime-safe.
  [[nodiscard]] Output Evaluate(double e, double de) const noexcept;
  /// The firing intervals of every rule for normalized e, ė (clipped), in consequents() order.
  /// Realtime-safe.
  void Fire(double e, double de, std::array<double, kFuzzyRules>& lower, std::array<double, kFuzzyRules>& upper) const noexcept;
  /// The upper and lower μ of the five input terms at normalized x, as Fire fuzzifies e and ė
  /// (the design report's membership plot). Realtime-safe.
  void Memberships(double x, std::array<double, kFuzzyTerms>& lower, std::array<double, kFuzzyTerms>& upper) const noexcept;
  /// The crisp consequents, sorted (the T1 output sets' centroids on [−1, 1]).
  [[nodiscard]] const std::array<double, kFuzzyRules>& consequents() const noexcept { return y_sorted_; }

 private:
  FuzzyPartition partition_;
  double upper_half_width_, lower_half_width_;
  TypeReduction reduction_;
  std::array<double, kFuzzyRules> y_sorted_{};
  std::array<uint8_t, kFuzzyRules> rule_e_{}, rule_de_{};  // the antecedent terms of each sorted rule
};

}  // namespace rotorlab::control
