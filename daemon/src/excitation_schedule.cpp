#include "rotorlab/daemon/excitation_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rotorlab::daemon {

ExcitationSchedule::ExcitationSchedule(const std::vector<config::ExcitationConfig>& entries, std::span<const std::string_view> inputs, double rate_hz)
    : period_s_(1.0 / rate_hz) {
  entries_.reserve(entries.size());
  for (const auto& e : entries) {
    const auto at = std::find(inputs.begin(), inputs.end(), e.channel);
    if (at == inputs.end()) throw std::invalid_argument("excitation: no input '" + e.channel + "'");
    // Cycle k runs at (k − 1) periods, as the [[schedule]]'s entries do.
    const uint64_t first = static_cast<uint64_t>(std::llround(e.t_s * rate_hz)) + 1;
    const auto cycles = static_cast<uint64_t>(std::ceil(e.signal.duration_s * rate_hz - 1e-9));
    entries_.push_back(Entry{control::ExcitationSignal(e.signal, period_s_), static_cast<size_t>(at - inputs.begin()), first, first + cycles,
                             e.open_loop, e.trim.has_value(), e.trim.value_or(0.0)});
  }
}

bool ExcitationSchedule::Apply(uint64_t cycle, double* u) noexcept {
  bool active = false;
  for (Entry& e : entries_) {
    if (cycle < e.first_cycle || cycle >= e.end_cycle) continue;
    if (e.open_loop && !e.has_trim) {
      e.trim = u[e.channel];  // the controller's output on the entry's first excited cycle, held
      e.has_trim = true;
    }
    const double value = e.signal.At(static_cast<double>(cycle - e.first_cycle) * period_s_);
    u[e.channel] = (e.open_loop ? e.trim : u[e.channel]) + value;
    active = true;
  }
  return active;
}

}  // namespace rotorlab::daemon
