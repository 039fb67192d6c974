#include "rotorlab/control/excitation.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace rotorlab::control {
namespace {

constexpr double kPi = 3.14159265358979323846;

// splitmix64: a portable, seedable stream (the same numbers on every platform and library).
uint64_t SplitMix(uint64_t& state) noexcept {
  uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double Uniform01(uint64_t& state) noexcept { return static_cast<double>(SplitMix(state) >> 11) * 0x1.0p-53; }

// Taps of maximum-length Fibonacci LFSRs, bit positions counted from 1 (the widely tabulated set,
// e.g. Xilinx XAPP052); the unit tests check that each one's period is 2^n − 1.
struct Taps {
  int bits;
  std::array<int, 4> at;
};
constexpr std::array<Taps, 10> kTaps{{{7, {7, 6, 0, 0}},
                                      {8, {8, 6, 5, 4}},
                                      {9, {9, 5, 0, 0}},
                                      {10, {10, 7, 0, 0}},
                                      {11, {11, 9, 0, 0}},
                                      {12, {12, 6, 4, 1}},
                                      {13, {13, 4, 3, 1}},
                                      {14, {14, 5, 3, 1}},
                                      {15, {15, 14, 0, 0}},
                                      {16, {16, 15, 13, 4}}}};

int HoldSamples(double hold_s, double period_s) { return std::max(1, static_cast<int>(std::lround(hold_s / period_s))); }

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("excitation: " + what);
}

}  // namespace

std::vector<uint8_t> MaximumLengthSequence(int bits, uint64_t start_state) {
  const auto* taps = std::find_if(kTaps.begin(), kTaps.end(), [bits](const Taps& t) { return t.bits == bits; });
  Require(taps != kTaps.end(), "no maximum-length taps for " + std::to_string(bits) + " bits");
  const uint64_t mask = (uint64_t{1} << bits) - 1;
  uint64_t state = start_state & mask;
  if (state == 0) state = 1;
  std::vector<uint8_t> out(static_cast<size_t>(mask));
  for (auto& bit : out) {
    bit = static_cast<uint8_t>(state & 1U);
    uint64_t feedback = 0;
    for (int tap : taps->at) {
      if (tap > 0) feedback ^= (state >> (bits - tap)) & 1U;
    }
    state = ((state >> 1) | (feedback << (bits - 1))) & mask;
  }
  return out;
}

ExcitationSignal::ExcitationSignal(const ExcitationSpec& spec, double period_s) : spec_(spec), period_s_(period_s) {
  Require(period_s > 0.0 && std::isfinite(period_s), "the sample period must be > 0");
  Require(spec.amplitude > 0.0 && std::isfinite(spec.amplitude), "amplitude must be > 0");
  Require(spec.duration_s > 0.0 && std::isfinite(spec.duration_s), "duration_s must be > 0");
  const double nyquist_hz = 0.5 / period_s;
  const size_t samples = static_cast<size_t>(std::ceil(spec.duration_s / period_s));
  uint64_t rng = spec.seed;
  switch (spec.kind) {
    case ExcitationKind::kPrbs: {
      Require(spec.band_hi_hz > 0.0 && spec.band_hi_hz <= nyquist_hz, "band_hz must be in (0, " + std::to_string(nyquist_hz) + "] Hz (half the rate)");
      hold_samples_ = HoldSamples(0.44 / spec.band_hi_hz, period_s);
      const size_t bits_needed = samples / static_cast<size_t>(hold_samples_) + 1;
      int n = 7;
      while (n < 16 && ((uint64_t{1} << n) - 1) < bits_needed) ++n;
      bits_ = MaximumLengthSequence(n, SplitMix(rng) % ((uint64_t{1} << n) - 1) + 1);
      break;
    }
    case ExcitationKind::kChirp:
      Require(spec.f0_hz >= 0.0 && spec.f1_hz > 0.0, "a chirp needs f0_hz >= 0 and f1_hz > 0");
      Require(std::max(spec.f0_hz, spec.f1_hz) <= nyquist_hz, "a chirp's frequencies must be at most " + std::to_string(nyquist_hz) + " Hz (half the rate)");
      break;
    case ExcitationKind::kMultisine: {
      const double base_hz = 1.0 / spec.duration_s;
      const double lo = spec.band_lo_hz > 0.0 ? spec.band_lo_hz : base_hz;
      Require(spec.band_hi_hz > 0.0 && spec.band_hi_hz <= nyquist_hz, "band_hz must be in (0, " + std::to_string(nyquist_hz) + "] Hz (half the rate)");
      Require(lo <= spec.band_hi_hz, "band_hz's lower edge is above its upper one");
      const auto first = static_cast<long>(std::max(1.0, std::ceil(lo / base_hz - 1e-9)));
      const auto last = static_cast<long>(std::floor(spec.band_hi_hz / base_hz + 1e-9));
      Require(last >= first, "no harmonic of 1/duration_s (" + std::to_string(base_hz) + " Hz) inside band_hz: make the run longer or the band wider");
      const long count = std::min<long>(64, last - first + 1);
      for (long i = 0; i < count; ++i) {
        const long k = count == 1 ? first : first + (last - first) * i / (count - 1);
        frequencies_hz_.push_back(static_cast<double>(k) * base_hz);
      }
      const auto components = static_cast<double>(frequencies_hz_.size());
      for (size_t i = 0; i < frequencies_hz_.size(); ++i) {
        const double k = static_cast<double>(i + 1);
        phases_rad_.push_back(-kPi * k * (k - 1.0) / components);  // Schroeder: a low crest factor
      }
      double peak = 0.0;
      const size_t grid = std::min<size_t>(samples, 200'000);
      for (size_t j = 0; j < grid; ++j) {
        const double t = spec.duration_s * static_cast<double>(j) / static_cast<double>(grid);
        double sum = 0.0;
        for (size_t i = 0; i < frequencies_hz_.size(); ++i) sum += std::sin(2.0 * kPi * frequencies_hz_[i] * t + phases_rad_[i]);
        peak = std::max(peak, std::abs(sum));
      }
      multisine_scale_ = peak > 0.0 ? spec.amplitude / peak : 0.0;
      break;
    }
    case ExcitationKind::kSteps: {
      Require(spec.band_hi_hz > 0.0 && spec.band_hi_hz <= nyquist_hz, "band_hz must be in (0, " + std::to_string(nyquist_hz) + "] Hz (half the rate)");
      hold_samples_ = HoldSamples(0.5 / spec.band_hi_hz, period_s);
      const size_t holds = samples / static_cast<size_t>(hold_samples_) + 1;
      levels_.reserve(holds);
      for (size_t i = 0; i < holds; ++i) levels_.push_back(spec.amplitude * (2.0 * Uniform01(rng) - 1.0));
      break;
    }
  }
}

double ExcitationSignal::At(double t_s) const noexcept {
  if (!(t_s >= 0.0) || t_s >= spec_.duration_s) return 0.0;
  // The sample index: times are whole periods, read back with a margin for rounding.
  const auto k = static_cast<size_t>(std::floor(t_s / period_s_ + 1e-6));
  switch (spec_.kind) {
    case ExcitationKind::kPrbs:
      return bits_[(k / static_cast<size_t>(hold_samples_)) % bits_.size()] != 0 ? spec_.amplitude : -spec_.amplitude;
    case ExcitationKind::kChirp: {
      const double phase = 2.0 * kPi * (spec_.f0_hz * t_s + 0.5 * (spec_.f1_hz - spec_.f0_hz) * t_s * t_s / spec_.duration_s);
      return spec_.amplitude * std::sin(phase);
    }
    case ExcitationKind::kMultisine: {
      double sum = 0.0;
      for (size_t i = 0; i < frequencies_hz_.size(); ++i) sum += std::sin(2.0 * kPi * frequencies_hz_[i] * t_s + phases_rad_[i]);
      return multisine_scale_ * sum;
    }
    case ExcitationKind::kSteps:
      return levels_[std::min(k / static_cast<size_t>(hold_samples_), levels_.size() - 1)];
  }
  return 0.0;
}

bool ParseExcitationKind(const char* text, ExcitationKind* kind) noexcept {
  static constexpr std::array<std::pair<const char*, ExcitationKind>, 4> kNames{
      {{"prbs", ExcitationKind::kPrbs}, {"chirp", ExcitationKind::kChirp}, {"multisine", ExcitationKind::kMultisine}, {"steps", ExcitationKind::kSteps}}};
  for (const auto& [name, k] : kNames) {
    if (std::strcmp(text, name) == 0) {
      *kind = k;
      return true;
    }
  }
  return false;
}

const char* ExcitationKindName(ExcitationKind kind) noexcept {
  switch (kind) {
    case ExcitationKind::kPrbs: return "prbs";
    case ExcitationKind::kChirp: return "chirp";
    case ExcitationKind::kMultisine: return "multisine";
    case ExcitationKind::kSteps: return "steps";
  }
  return "?";
}

}  // namespace rotorlab::control
