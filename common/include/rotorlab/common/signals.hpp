#pragma once
// Process-wide termination request from SIGINT/SIGTERM, and reload requests from SIGHUP, polled by
// loops. The handler only stores
// to a lock-free atomic (async-signal-safe). Install: not realtime-safe. Poll: realtime-safe.

#include <atomic>
#include <csignal>

namespace rotorlab {

inline std::atomic<int>& TerminationSignal() noexcept {
  static std::atomic<int> signal_number{0};
  return signal_number;
}

inline void InstallTerminationHandler() noexcept {
  struct sigaction sa {};
  sa.sa_handler = [](int sig) { TerminationSignal().store(sig, std::memory_order_relaxed); };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

inline bool TerminationRequested() noexcept { return TerminationSignal().load(std::memory_order_relaxed) != 0; }

/// SIGHUP (reload), counted by its handler; TakeHangup() consumes one request.
inline std::atomic<int>& HangupCount() noexcept {
  static std::atomic<int> count{0};
  return count;
}

inline void InstallHangupHandler() noexcept {
  struct sigaction sa {};
  sa.sa_handler = [](int) { HangupCount().fetch_add(1, std::memory_order_relaxed); };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGHUP, &sa, nullptr);
}

inline bool TakeHangup() noexcept { return HangupCount().exchange(0, std::memory_order_relaxed) != 0; }

}  // namespace rotorlab
