#pragma once
// The deployment's [[excitation]] entries on the RT cycle (docs/identification.md): from its first
// cycle to its last, an entry adds its signal to the controller's output on its input, or, open
// loop, replaces that input with trim + signal (no trim given: the controller's output on the
// entry's first excited cycle, held). Only while the controller runs: a rig at its safe output (waiting,
// stale sensor, latched fault) is not excited, and the envelope and every other check stay on.
// The signal's time is its cycle count times the nominal period, so a run on simulated time and one
// on the wall clock see the same samples.
//
// Construction is configuration time (not realtime-safe; throws std::invalid_argument); Apply is
// realtime-safe.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/control/excitation.hpp"

namespace rotorlab::daemon {

class ExcitationSchedule {
 public:
  /// `inputs`: the plant's input names (the entries' channels are among them: CheckAgainstPlant).
  ExcitationSchedule(const std::vector<config::ExcitationConfig>& entries, std::span<const std::string_view> inputs, double rate_hz);

  /// RT. This cycle's excitation (cycle 1 is t = 0) applied to the controller's output u; true if
  /// an entry was active.
  bool Apply(uint64_t cycle, double* u) noexcept;

  [[nodiscard]] bool empty() const noexcept { return entries_.empty(); }

 private:
  struct Entry {
    control::ExcitationSignal signal;
    size_t channel;
    uint64_t first_cycle, end_cycle;  // active in [first_cycle, end_cycle)
    bool open_loop;
    bool has_trim;
    double trim;
  };
  std::vector<Entry> entries_;
  double period_s_;
};

}  // namespace rotorlab::daemon
