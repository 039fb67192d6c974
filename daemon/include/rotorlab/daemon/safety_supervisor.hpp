#pragma once
// The safety supervisor (issue 10, docs/architecture.md §6): per rig, independent of the controller, it
// judges every cycle's measurement and the controller's result, and latches the first fault
// until an explicit reset. The executive applies the safe output in the cycle a fault is found.
//
// What it judges:
//   sensor_stale     no fresh sample (by sequence number, never by repeated values) for
//                    safety.stale_fault_ms; shorter gaps beyond executive.sensor_timeout_ms give
//                    the safe output without latching ("sensor_stale" state, recovers by itself)
//   sensor_invalid   a non-finite measurement
//   envelope         a measured output outside [rig.output_min, rig.output_max]
//   rate             |dy/dt| above rig.output_rate_max, judged over rig.rate_window_ms (the
//                    newest sample at least that old; a window keeps sensor noise from faking a speed)
//   non_finite_output, controller_error, time_budget (safety.budget_strikes consecutive cycles
//                    over the budget), controller_crash, controller_hang   the controller's
//
// Everything here is realtime-safe (no allocation, no locks, no syscalls) except Describe().

#include <cstdint>
#include <limits>
#include <string>

#include "rotorlab/ipc/messages.hpp"

namespace rotorlab::daemon {

/// Stable names: Status.latched_fault, Event messages, docs/reliability.md.
enum class Fault : uint8_t {
  kNone = 0,
  kSensorStale,
  kSensorInvalid,
  kEnvelope,
  kRate,
  kNonFiniteOutput,
  kControllerError,
  kTimeBudget,
  kControllerCrash,
  kControllerHang,
};
/// RT-safe. "" for kNone.
const char* FaultName(Fault fault) noexcept;

/// What was latched: which fault, at which cycle, on which channel, with which value and limit.
struct FaultRecord {
  Fault fault = Fault::kNone;
  uint64_t cycle = 0;
  int32_t channel = -1;  ///< output (sensor, envelope, rate) or input (non-finite output); −1: none
  double value = 0.0;    ///< the offending value (age [ms], y, |dy/dt|, u, time [µs], signal number)
  double limit = 0.0;    ///< the limit it broke
};

/// Not realtime-safe. One line: "envelope: y[1] = 1.31 outside the envelope (bound 1.2) at cycle
/// 5120" (without the cycle for a log line that starts with it).
std::string Describe(const FaultRecord& record, bool with_cycle = true);

struct SafetyLimits {
  uint32_t n_y = 0;
  double y_min[ipc::kMaxChannels];
  double y_max[ipc::kMaxChannels];
  double rate_max[ipc::kMaxChannels];
  int64_t rate_window_ns = 20'000'000;   ///< a rate is |y − y_then| / span with span ≥ this (or the oldest kept)
  int64_t stale_gap_ns = 50'000'000;     ///< safe output, not latched
  int64_t stale_fault_ns = 250'000'000;  ///< latched
  uint32_t budget_strikes = 3;
  SafetyLimits() noexcept;  ///< no envelope: ±inf
};

/// Fresh samples kept for the rate window: at 1 kHz, 63 ms of history; at higher rates a window
/// longer than 63 samples is cut to them.
inline constexpr uint32_t kRateHistory = 64;

class SafetySupervisor {
 public:
  explicit SafetySupervisor(const SafetyLimits& limits) noexcept : limits_(limits) {}

  enum class SensorVerdict : uint8_t { kOk, kWaiting, kStale, kFault };
  /// RT-safe. This cycle's measurement: have_sample (one ever arrived), fresh (its sequence
  /// number advanced this cycle), age_ns (since the last fresh one), y and its timestamp. Latches
  /// sensor_stale and sensor_invalid; records an envelope or rate breach in breach(). kFault when
  /// a fault is latched.
  SensorVerdict CheckSensor(uint64_t cycle, bool have_sample, bool fresh, int64_t age_ns, const double* y, int64_t t_sample_ns) noexcept;

  /// RT-safe. A cycle whose controller ran over its budget (outside any rollback window): latches
  /// time_budget after budget_strikes in a row; a cycle within budget clears the count.
  bool CountBudget(uint64_t cycle, bool over, double took_us, double budget_us) noexcept;

  /// RT-safe. Latch `record` unless a fault is latched already (the first one stays).
  void Latch(const FaultRecord& record) noexcept;

  /// This cycle's envelope or rate breach, found by CheckSensor and not latched by it: inside a
  /// rollback window the executive rolls the new controller back instead; outside, it latches it.
  [[nodiscard]] const FaultRecord& breach() const noexcept { return breach_; }
  [[nodiscard]] bool latched() const noexcept { return latched_.fault != Fault::kNone; }
  [[nodiscard]] const FaultRecord& latched_fault() const noexcept { return latched_; }
  [[nodiscard]] uint64_t faults_latched() const noexcept { return count_; }

  /// RT-safe. Clear the latch, unless the cause is still there: a stale or invalid sensor, an
  /// output outside the envelope (judged on the last measurement). Returns what still holds
  /// (kNone: cleared).
  Fault Reset(bool sensor_fresh_now) noexcept;

 private:
  SafetyLimits limits_;
  FaultRecord latched_;
  uint64_t count_ = 0;
  uint32_t strikes_ = 0;
  // The rate window's history of fresh, finite samples inside the envelope (a ring).
  double history_y_[kRateHistory][ipc::kMaxChannels] = {};
  int64_t history_t_ns_[kRateHistory] = {};
  uint32_t history_next_ = 0, history_count_ = 0;
  // The sample the rate is judged against: the newest at least the window old, or the oldest kept
  // when the ring is full and spans less; -1 when there is none yet (a rate needs a window's span).
  [[nodiscard]] int RateBase(int64_t t_sample_ns) const noexcept;
  Fault last_bad_ = Fault::kNone;  // what was wrong with the last fresh measurement
  FaultRecord breach_;
};

}  // namespace rotorlab::daemon
