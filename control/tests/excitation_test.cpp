// Excitation signals (control/excitation.hpp): each LFSR is maximum-length, each kind stays within
// its amplitude, holds whole samples, sweeps or spans the band it was asked for, and the seed alone
// decides the random parts.
#include "rotorlab/control/excitation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

using rotorlab::control::ExcitationKind;
using rotorlab::control::ExcitationSignal;
using rotorlab::control::ExcitationSpec;
using rotorlab::control::MaximumLengthSequence;

namespace {
ExcitationSpec Spec(ExcitationKind kind, double amplitude, double duration_s, double band_hi_hz) {
  ExcitationSpec s;
  s.kind = kind;
  s.amplitude = amplitude;
  s.duration_s = duration_s;
  s.band_hi_hz = band_hi_hz;
  return s;
}
std::vector<double> Samples(const ExcitationSignal& x, double period_s) {
  std::vector<double> out;
  for (size_t k = 0; static_cast<double>(k) * period_s < x.spec().duration_s; ++k) out.push_back(x.At(static_cast<double>(k) * period_s));
  return out;
}
}  // namespace

TEST(Excitation, EveryLfsrIsMaximumLength) {
  for (int bits = 7; bits <= 16; ++bits) {
    const auto seq = MaximumLengthSequence(bits, 1);
    const size_t period = (size_t{1} << bits) - 1;
    ASSERT_EQ(seq.size(), period);
    size_t ones = 0;
    for (auto b : seq) ones += b;
    EXPECT_EQ(ones, size_t{1} << (bits - 1)) << bits << " bits: an m-sequence has one more 1 than 0s";
    // No shorter period: every window of `bits` values is a distinct non-zero state.
    std::set<uint32_t> windows;
    for (size_t i = 0; i < period; ++i) {
      uint32_t w = 0;
      for (int j = 0; j < bits; ++j) w = (w << 1) | seq[(i + static_cast<size_t>(j)) % period];
      windows.insert(w);
    }
    EXPECT_EQ(windows.size(), period) << bits << " bits";
  }
}

TEST(Excitation, PrbsIsTwoLevelsHeldForWholeBitsAndSeeded) {
  const double period_s = 0.01;
  const ExcitationSignal a(Spec(ExcitationKind::kPrbs, 0.1, 60.0, 2.0), period_s);
  EXPECT_EQ(a.samples_per_hold(), 22);  // 0.44 / 2 Hz = 0.22 s
  const auto x = Samples(a, period_s);
  for (size_t k = 0; k < x.size(); ++k) {
    ASSERT_TRUE(x[k] == 0.1 || x[k] == -0.1) << k;
    if (k % 22 != 0) {
      ASSERT_EQ(x[k], x[k - 1]) << "a bit changes only at a bit boundary, sample " << k;
    }
  }
  ExcitationSpec other = a.spec();
  other.seed = 2;
  EXPECT_EQ(Samples(ExcitationSignal(a.spec(), period_s), period_s), x) << "the same seed, the same signal";
  EXPECT_NE(Samples(ExcitationSignal(other, period_s), period_s), x);
  EXPECT_EQ(a.At(-0.01), 0.0);
  EXPECT_EQ(a.At(60.0), 0.0);
}

TEST(Excitation, ChirpSweepsFromF0ToF1) {
  ExcitationSpec s = Spec(ExcitationKind::kChirp, 0.2, 100.0, 0.0);
  s.f0_hz = 0.1;
  s.f1_hz = 2.0;
  const double period_s = 0.001;
  const ExcitationSignal c(s, period_s);
  const auto x = Samples(c, period_s);
  auto crossings_per_s = [&](double from_s, double to_s) {
    int n = 0;
    for (size_t k = static_cast<size_t>(from_s / period_s) + 1; k < static_cast<size_t>(to_s / period_s); ++k) n += (x[k - 1] < 0) != (x[k] < 0);
    return n / (to_s - from_s);
  };
  // Two zero crossings per cycle: the instantaneous frequency f0 + (f1 − f0) t / duration.
  EXPECT_NEAR(crossings_per_s(0, 20) / 2, 0.1 + 1.9 * 10 / 100, 0.05);
  EXPECT_NEAR(crossings_per_s(90, 100) / 2, 0.1 + 1.9 * 95 / 100, 0.05);
  for (double v : x) ASSERT_LE(std::abs(v), 0.2 + 1e-12);
}

TEST(Excitation, MultisineHasItsHarmonicsInTheBandAndPeaksAtTheAmplitude) {
  ExcitationSpec s = Spec(ExcitationKind::kMultisine, 0.05, 50.0, 1.0);
  s.band_lo_hz = 0.1;
  const double period_s = 0.01;
  const ExcitationSignal m(s, period_s);
  ASSERT_EQ(m.frequencies_hz().size(), 46U);  // 0.10, 0.12, …, 1.00: harmonics of 1/50 s
  EXPECT_NEAR(m.frequencies_hz().front(), 0.1, 1e-12);
  EXPECT_NEAR(m.frequencies_hz().back(), 1.0, 1e-12);
  const auto x = Samples(m, period_s);
  double peak = 0, mean = 0;
  for (double v : x) {
    peak = std::max(peak, std::abs(v));
    mean += v / static_cast<double>(x.size());
  }
  EXPECT_NEAR(peak, 0.05, 1e-9);
  EXPECT_NEAR(mean, 0.0, 1e-4);
  // A flat spectrum: over the whole period every harmonic's DFT bin has the same magnitude, and a
  // bin above the band holds nothing.
  auto bin = [&](double f) {
    double re = 0, im = 0;
    for (size_t k = 0; k < x.size(); ++k) {
      re += x[k] * std::cos(2 * M_PI * f * static_cast<double>(k) * period_s);
      im += x[k] * std::sin(2 * M_PI * f * static_cast<double>(k) * period_s);
    }
    return std::hypot(re, im) / static_cast<double>(x.size());
  };
  const double first = bin(m.frequencies_hz().front());
  for (double f : m.frequencies_hz()) EXPECT_NEAR(bin(f), first, 1e-6 * first) << f << " Hz";
  EXPECT_LT(bin(1.5), 1e-6 * first) << "nothing above the band";
  EXPECT_LT(bin(0.06), 1e-6 * first) << "nothing below it";
}

TEST(Excitation, StepsAreSeededLevelsWithinTheAmplitude) {
  const double period_s = 0.005;
  const ExcitationSignal st(Spec(ExcitationKind::kSteps, 0.3, 20.0, 0.5), period_s);
  EXPECT_EQ(st.samples_per_hold(), 200);  // 0.5 / 0.5 Hz = 1 s
  const auto x = Samples(st, period_s);
  std::set<double> levels(x.begin(), x.end());
  EXPECT_EQ(levels.size(), 20U);
  for (double v : levels) EXPECT_LE(std::abs(v), 0.3);
}

TEST(Excitation, RefusesWhatItCannotGenerate) {
  EXPECT_THROW(ExcitationSignal(Spec(ExcitationKind::kPrbs, 0.1, 10, 80.0), 0.01), std::invalid_argument) << "above Nyquist";
  EXPECT_THROW(ExcitationSignal(Spec(ExcitationKind::kPrbs, 0.0, 10, 1.0), 0.01), std::invalid_argument);
  EXPECT_THROW(ExcitationSignal(Spec(ExcitationKind::kPrbs, 0.1, 0, 1.0), 0.01), std::invalid_argument);
  ExcitationSpec narrow = Spec(ExcitationKind::kMultisine, 0.1, 10, 0.15);
  narrow.band_lo_hz = 0.12;  // harmonics of 0.1 Hz: none in [0.12, 0.15]
  EXPECT_THROW(ExcitationSignal(narrow, 0.01), std::invalid_argument);
  EXPECT_THROW(ExcitationSignal(Spec(ExcitationKind::kChirp, 0.1, 10, 0), 0.01), std::invalid_argument) << "a chirp needs f1_hz";
}
