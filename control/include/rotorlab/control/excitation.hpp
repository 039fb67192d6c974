#pragma once
// Excitation signals for system identification (docs/identification.md): one signal of zero mean
// (±amplitude at most) over [0, duration], from its kind, band and seed, as a pure function of the
// cycle's time. The same spec and sample period give the same samples on every machine: the
// random parts come from a splitmix64 stream of the seed, not from <random>'s distributions.
//   PRBS       a maximum-length sequence (an LFSR of 7 to 16 bits, long enough not to repeat in
//              the duration if it can), ±amplitude; bit period 0.44 / band_hi_hz rounded to whole
//              samples, so its spectrum is 3 dB down at band_hi_hz; the seed picks the LFSR's
//              starting state
//   chirp      amplitude · sin(2π (f0 t + (f1 − f0) t² / (2 duration))): a linear sweep f0 → f1
//   multisine  harmonics of 1/duration inside [band_lo_hz, band_hi_hz] (at most 64), Schroeder's
//              phases, scaled so that the peak over the period is the amplitude
//   steps      levels uniform in [−amplitude, amplitude] from the seed, each held for
//              0.5 / band_hi_hz rounded to whole samples
// Construction is configuration time (not realtime-safe, throws std::invalid_argument); At is
// realtime-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rotorlab::control {

enum class ExcitationKind : uint8_t { kPrbs, kChirp, kMultisine, kSteps };

struct ExcitationSpec {
  ExcitationKind kind = ExcitationKind::kPrbs;
  double amplitude = 0.0;   ///< [input units] > 0
  double duration_s = 0.0;  ///< > 0
  double band_lo_hz = 0.0;  ///< multisine: the lowest frequency (0: 1/duration)
  double band_hi_hz = 0.0;  ///< PRBS, multisine, steps: the band's upper edge [Hz] > 0
  double f0_hz = 0.0;       ///< chirp: the start frequency [Hz] ≥ 0
  double f1_hz = 0.0;       ///< chirp: the end frequency [Hz] > 0
  uint64_t seed = 1;        ///< PRBS, steps (chirp and multisine are deterministic)
};

class ExcitationSignal {
 public:
  /// @param period_s the sample period the signal is read at (PRBS bits and steps are whole
  /// samples). @throws std::invalid_argument naming the bad field.
  ExcitationSignal(const ExcitationSpec& spec, double period_s);

  /// The signal at t_s from its start; 0 outside [0, duration). Realtime-safe.
  [[nodiscard]] double At(double t_s) const noexcept;

  [[nodiscard]] const ExcitationSpec& spec() const noexcept { return spec_; }
  /// PRBS: samples per bit; steps: samples per level; else 0.
  [[nodiscard]] int samples_per_hold() const noexcept { return hold_samples_; }
  /// Multisine: the frequencies [Hz]; else empty.
  [[nodiscard]] const std::vector<double>& frequencies_hz() const noexcept { return frequencies_hz_; }

 private:
  ExcitationSpec spec_;
  double period_s_;
  int hold_samples_ = 0;
  std::vector<uint8_t> bits_;      // PRBS: one period of the sequence
  std::vector<double> levels_;     // steps: one level per hold
  std::vector<double> frequencies_hz_, phases_rad_;
  double multisine_scale_ = 1.0;   // amplitude / peak of the unscaled sum
};

/// One period (2^bits − 1 values, 0 or 1) of the maximum-length sequence of a `bits`-bit LFSR
/// (7 to 16) from a non-zero start state. Not realtime-safe. @throws std::invalid_argument.
std::vector<uint8_t> MaximumLengthSequence(int bits, uint64_t start_state);

/// "prbs" | "chirp" | "multisine" | "steps" (the [[excitation]] signal key); false if none.
/// Realtime-safe.
bool ParseExcitationKind(const char* text, ExcitationKind* kind) noexcept;
/// Realtime-safe.
const char* ExcitationKindName(ExcitationKind kind) noexcept;

}  // namespace rotorlab::control
