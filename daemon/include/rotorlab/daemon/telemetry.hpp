#pragma once
// RT → non-RT telemetry: the RT thread pushes one POD record per cycle into a lock-free ring
// (drop and count when full, never block); the telemetry thread publishes decimated State and
// periodic Status over DDS and logs with spdlog (docs/architecture.md §5).

#include <atomic>
#include <cstdint>
#include <string>

#include "rotorlab/ipc/messages.hpp"
#include "rotorlab/rt/latency_histogram.hpp"
#include "rotorlab/rt/spsc_ring.hpp"

namespace rotorlab::daemon {

/// The rig's safety state (Status.safety). All but kOk mean the safe output is applied.
///   kWaitingForSensor  no sample yet (start-up)
///   kSensorStale       no fresh sample for executive.sensor_timeout_ms: recovers by itself, unless
///                      it lasts safety.stale_fault_ms, which latches a fault
///   kFault             a fault is latched (SafetySupervisor) until `rotorlab reset`
enum class Safety : uint8_t { kOk = 0, kWaitingForSensor = 1, kSensorStale = 2, kFault = 3 };
const char* SafetyName(Safety s) noexcept;

struct TelemetryRecord {
  uint64_t cycle = 0;
  uint64_t fresh_cycle = 0;  ///< the cycle of the last fresh sensor sample (0: none yet)
  int64_t t_ns = 0;  ///< wake-up time relative to the executive's start [ns]
  int64_t pushed_ns = 0;  ///< when the RT thread pushed it, relative to the start [ns, CLOCK_MONOTONIC]
  uint8_t n_y = 0, n_r = 0, n_u = 0;
  Safety safety = Safety::kOk;
  uint8_t controller_slot = 0;  ///< which controller produced u (Executive's name table)
  double y[ipc::kMaxChannels] = {};
  double r[ipc::kMaxChannels] = {};
  double u[ipc::kMaxChannels] = {};
};

inline constexpr size_t kTelemetryRingCapacity = 1024;  // ≈ 1 s at 1 kHz
using TelemetryRing = rt::SpscRing<TelemetryRecord, kTelemetryRingCapacity>;

/// Counters written by the RT thread (relaxed), read by the telemetry thread.
struct LoopStats {
  std::atomic<uint64_t> cycle{0};
  std::atomic<uint64_t> overruns{0};
  std::atomic<uint64_t> missed{0};
  std::atomic<uint64_t> sensor_samples{0};
  std::atomic<uint64_t> stale_cycles{0};
  std::atomic<uint64_t> commands{0};   ///< actuator commands published
  std::atomic<uint64_t> swaps{0};      ///< controller swaps committed
  std::atomic<uint64_t> rollbacks{0};  ///< automatic rollbacks (controller or parameters)
  std::atomic<uint8_t> safety{0};
  std::atomic<bool> running{false};
};

/// Per-cycle measurements in fixed-memory histograms (issue 4): written by the RT thread, read by
/// the telemetry thread, reset at a cycle boundary by the RT thread on request.
struct LoopTiming {
  rt::LatencyHistogram wake_latency;
  rt::LatencyHistogram sample_age;
  rt::LatencyHistogram controller_time;
  rt::LatencyHistogram cycle_time;
  std::atomic<uint64_t> reset_cycle{0};
};

}  // namespace rotorlab::daemon
