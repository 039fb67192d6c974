#include "rotorlab/daemon/safety_supervisor.hpp"

#include <cmath>
#include <algorithm>
#include <cstdio>

namespace rotorlab::daemon {

const char* FaultName(Fault fault) noexcept {
  switch (fault) {
    case Fault::kNone: return "";
    case Fault::kSensorStale: return "sensor_stale";
    case Fault::kSensorInvalid: return "sensor_invalid";
    case Fault::kEnvelope: return "envelope";
    case Fault::kRate: return "rate";
    case Fault::kNonFiniteOutput: return "non_finite_output";
    case Fault::kControllerError: return "controller_error";
    case Fault::kTimeBudget: return "time_budget";
    case Fault::kControllerCrash: return "controller_crash";
    case Fault::kControllerHang: return "controller_hang";
  }
  return "";
}

std::string Describe(const FaultRecord& r, bool with_cycle) {
  char text[256];
  const int ch = r.channel;
  switch (r.fault) {
    case Fault::kNone: return "";
    case Fault::kSensorStale: std::snprintf(text, sizeof text, "no fresh sensor sample for %.1f ms (limit %.1f ms)", r.value, r.limit); break;
    case Fault::kSensorInvalid: std::snprintf(text, sizeof text, "y[%d] is not finite", ch); break;
    case Fault::kEnvelope: std::snprintf(text, sizeof text, "y[%d] = %.6g outside the envelope (bound %.6g)", ch, r.value, r.limit); break;
    case Fault::kRate: std::snprintf(text, sizeof text, "|dy[%d]/dt| = %.6g per s above %.6g", ch, r.value, r.limit); break;
    case Fault::kNonFiniteOutput: std::snprintf(text, sizeof text, "the controller's u[%d] is not finite", ch); break;
    case Fault::kControllerError: std::snprintf(text, sizeof text, "the controller returned an error (status %d)", static_cast<int>(r.value)); break;
    case Fault::kTimeBudget: std::snprintf(text, sizeof text, "the controller took %.1f us, over its %.1f us budget, %d cycles in a row", r.value, r.limit, ch); break;
    case Fault::kControllerCrash: std::snprintf(text, sizeof text, "the controller crashed (signal %d); it is quarantined", static_cast<int>(r.value)); break;
    case Fault::kControllerHang: std::snprintf(text, sizeof text, "the controller did not return within %.0f ms and was interrupted; it is quarantined", r.limit); break;
  }
  return std::string(FaultName(r.fault)) + ": " + text + (with_cycle ? " at cycle " + std::to_string(r.cycle) : "");
}

SafetyLimits::SafetyLimits() noexcept {
  for (uint32_t i = 0; i < ipc::kMaxChannels; ++i) {
    y_min[i] = -std::numeric_limits<double>::infinity();
    y_max[i] = std::numeric_limits<double>::infinity();
    rate_max[i] = std::numeric_limits<double>::infinity();
  }
}

void SafetySupervisor::Latch(const FaultRecord& record) noexcept {
  if (latched()) return;
  latched_ = record;
  ++count_;
}

SafetySupervisor::SensorVerdict SafetySupervisor::CheckSensor(uint64_t cycle, bool have_sample, bool fresh, int64_t age_ns, const double* y,
                                                              int64_t t_sample_ns) noexcept {
  breach_ = FaultRecord{};
  if (!have_sample) return latched() ? SensorVerdict::kFault : SensorVerdict::kWaiting;
  if (fresh) {
    Fault bad = Fault::kNone;
    const int base = RateBase(t_sample_ns);
    for (uint32_t i = 0; i < limits_.n_y; ++i) {
      if (!std::isfinite(y[i])) {
        Latch({Fault::kSensorInvalid, cycle, static_cast<int32_t>(i), y[i], 0.0});
        bad = Fault::kSensorInvalid;
      } else if (y[i] < limits_.y_min[i] || y[i] > limits_.y_max[i]) {
        if (breach_.fault == Fault::kNone) breach_ = {Fault::kEnvelope, cycle, static_cast<int32_t>(i), y[i], y[i] < limits_.y_min[i] ? limits_.y_min[i] : limits_.y_max[i]};
        if (bad == Fault::kNone) bad = Fault::kEnvelope;
      } else if (base >= 0 && std::isfinite(limits_.rate_max[i])) {
        const double rate = std::abs(y[i] - history_y_[base][i]) / (1e-9 * static_cast<double>(t_sample_ns - history_t_ns_[base]));
        if (rate > limits_.rate_max[i]) {
          if (breach_.fault == Fault::kNone) breach_ = {Fault::kRate, cycle, static_cast<int32_t>(i), rate, limits_.rate_max[i]};
          if (bad == Fault::kNone) bad = Fault::kRate;
        }
      }
    }
    last_bad_ = bad;
    if (bad == Fault::kNone || bad == Fault::kRate) {  // a rate is judged only against a finite sample inside the envelope
      if (history_count_ > 0 && t_sample_ns <= history_t_ns_[(history_next_ + kRateHistory - 1) % kRateHistory]) history_count_ = 0;  // time went back
      for (uint32_t i = 0; i < limits_.n_y; ++i) history_y_[history_next_][i] = y[i];
      history_t_ns_[history_next_] = t_sample_ns;
      history_next_ = (history_next_ + 1) % kRateHistory;
      history_count_ = std::min(history_count_ + 1, kRateHistory);
    } else {
      history_count_ = 0;
    }
  } else if (age_ns > limits_.stale_fault_ns) {
    Latch({Fault::kSensorStale, cycle, -1, 1e-6 * static_cast<double>(age_ns), 1e-6 * static_cast<double>(limits_.stale_fault_ns)});
    history_count_ = 0;
  } else if (age_ns > limits_.stale_gap_ns) {
    history_count_ = 0;  // the rate across a gap would be a jump, not a speed
    return latched() ? SensorVerdict::kFault : SensorVerdict::kStale;
  }
  return latched() ? SensorVerdict::kFault : SensorVerdict::kOk;
}

int SafetySupervisor::RateBase(int64_t t_sample_ns) const noexcept {
  for (uint32_t back = 1; back <= history_count_; ++back) {
    const uint32_t j = (history_next_ + kRateHistory - back) % kRateHistory;
    if (t_sample_ns - history_t_ns_[j] >= limits_.rate_window_ns) return static_cast<int>(j);
  }
  if (history_count_ == kRateHistory && t_sample_ns > history_t_ns_[history_next_]) return static_cast<int>(history_next_);  // the oldest kept
  return -1;
}

bool SafetySupervisor::CountBudget(uint64_t cycle, bool over, double took_us, double budget_us) noexcept {
  if (!over) {
    strikes_ = 0;
    return false;
  }
  if (++strikes_ < limits_.budget_strikes) return false;
  Latch({Fault::kTimeBudget, cycle, static_cast<int32_t>(strikes_), took_us, budget_us});
  strikes_ = 0;
  return true;
}

Fault SafetySupervisor::Reset(bool sensor_fresh_now) noexcept {
  if (!latched()) return Fault::kNone;
  if (!sensor_fresh_now) return Fault::kSensorStale;
  // The rate of the last sample pair is history; a value still bad or outside the envelope is not.
  if (last_bad_ == Fault::kSensorInvalid || last_bad_ == Fault::kEnvelope) return last_bad_;
  latched_ = FaultRecord{};
  strikes_ = 0;
  return Fault::kNone;
}

}  // namespace rotorlab::daemon
