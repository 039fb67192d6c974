#pragma once
// Time helpers on CLOCK_MONOTONIC, shared by every process on the host so that a sample's age
// can be judged across processes. Realtime-safe: clock_gettime is a vDSO call, no allocation.

#include <cstdint>
#include <ctime>

namespace rotorlab {

inline constexpr int64_t kNsPerSecond = 1'000'000'000;
inline constexpr int64_t kNsPerMs = 1'000'000;
inline constexpr int64_t kNsPerUs = 1'000;

/// Nanoseconds on CLOCK_MONOTONIC. Realtime-safe.
inline int64_t MonotonicNowNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

/// Convert nanoseconds to a timespec. Realtime-safe.
/// CLOCK_REALTIME [ns since 1970]: comparable across machines (NTP), for command stamps only.
/// Realtime-safe (vDSO), but never for deadlines: it jumps when the clock is set.
inline int64_t RealtimeNowNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

inline constexpr timespec ToTimespec(int64_t ns) noexcept {
  return timespec{static_cast<time_t>(ns / kNsPerSecond), static_cast<long>(ns % kNsPerSecond)};
}

inline constexpr double NsToSeconds(int64_t ns) noexcept { return static_cast<double>(ns) * 1e-9; }

}  // namespace rotorlab
