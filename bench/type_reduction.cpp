// Type reduction time, Enhanced Karnik–Mendel against Karnik–Mendel on the same problems in the
// same run (bench/type_reduction.sh prints the ratio; Wu & Mendel 2009 report about 0.6).
// Two problem sets: the IT2 FLC's own firing intervals over its input space (25 rules, Table 5.1),
// and random intervals of N rules.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <random>
#include <vector>

#include "rotorlab/control/fuzzy.hpp"

namespace {

struct Problem {
  std::vector<double> y, lower, upper;
};

// Random problems of n rules: sorted consequents, nested firing intervals, some rules off.
std::vector<Problem> RandomProblems(size_t n) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Problem> out(256);
  for (auto& p : out) {
    p.y.resize(n);
    p.lower.resize(n);
    p.upper.resize(n);
    for (size_t i = 0; i < n; ++i) {
      p.y[i] = 2.0 * u01(rng) - 1.0;
      p.upper[i] = u01(rng);
      p.lower[i] = p.upper[i] * u01(rng);
    }
    std::sort(p.y.begin(), p.y.end());
  }
  return out;
}

// The 25-rule problems the IT2 FLC meets: Table 5.1's consequents and the firing intervals of
// the δ = 0.2 FOU over a grid of (e, ė).
std::vector<Problem> FlcProblems() {
  const rotorlab::control::IntervalType2Flc flc(rotorlab::control::FuzzyPartition{}, rotorlab::control::ThesisRuleTable(), 0.2,
                                                rotorlab::control::TypeReduction::kKarnikMendel);
  std::vector<Problem> out;
  std::array<double, rotorlab::control::kFuzzyRules> lower{}, upper{};
  for (int i = 0; i <= 30; ++i) {
    for (int j = 0; j <= 30; ++j) {
      flc.Fire(-1.0 + i / 15.0, -1.0 + j / 15.0, lower, upper);
      out.push_back({std::vector<double>(flc.consequents().begin(), flc.consequents().end()), std::vector<double>(lower.begin(), lower.end()),
                     std::vector<double>(upper.begin(), upper.end())});
    }
  }
  return out;
}

template <rotorlab::control::TypeReducedInterval (*Reduce)(std::span<const double>, std::span<const double>, std::span<const double>) noexcept>
void Run(benchmark::State& state, const std::vector<Problem>& problems) {
  size_t k = 0;
  for (auto _ : state) {
    const Problem& p = problems[k++ % problems.size()];
    benchmark::DoNotOptimize(Reduce(p.y, p.lower, p.upper));
  }
}

void KmFlc(benchmark::State& s) {
  static const auto problems = FlcProblems();
  Run<rotorlab::control::KarnikMendel>(s, problems);
}
void EkmFlc(benchmark::State& s) {
  static const auto problems = FlcProblems();
  Run<rotorlab::control::EnhancedKarnikMendel>(s, problems);
}
void KmRandom(benchmark::State& s) { Run<rotorlab::control::KarnikMendel>(s, RandomProblems(static_cast<size_t>(s.range(0)))); }
void EkmRandom(benchmark::State& s) { Run<rotorlab::control::EnhancedKarnikMendel>(s, RandomProblems(static_cast<size_t>(s.range(0)))); }

}  // namespace

BENCHMARK(KmFlc);
BENCHMARK(EkmFlc);
BENCHMARK(KmRandom)->Arg(25)->Arg(100)->Arg(1000);
BENCHMARK(EkmRandom)->Arg(25)->Arg(100)->Arg(1000);
BENCHMARK_MAIN();
