#pragma once
// rotorlab-sim's log kept off its sample loop. The loop runs at SCHED_FIFO just below the daemon,
// and a write(2) of the log's buffer can block for as long as the file system likes (100 ms was
// seen in CI, on a disk that other tests were writing: the daemon then ran 49 cycles without a
// sample). So Row() only copies the period's values into a lock-free ring; a writer thread at
// normal priority formats and writes them through SimLog.
//
// When the ring is full (the writer stalled for seconds) a realtime simulator drops the row and
// counts it (dropped(), in the exit summary as log_rows_dropped); a lockstep one waits, since its
// time stands still anyway and its log must be complete to compare byte for byte.

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <thread>

#include "rotorlab/control/fixed_vector.hpp"
#include "rotorlab/common/signal_limits.hpp"
#include "rotorlab/rt/spsc_ring.hpp"
#include "sim_log.hpp"
#include "simulator.hpp"

namespace rotorlab::sim {

class QueuedSimLog {
 public:
  enum class WhenFull { kDrop, kWait };

  /// An empty path disables the log. Starts the writer thread (normal priority: create this before
  /// the process raises its own). @throws std::runtime_error if the file cannot be created.
  QueuedSimLog(const std::string& path, const plants::Plant& plant, WhenFull when_full);
  /// Writes every queued row, then closes the file.
  ~QueuedSimLog();
  QueuedSimLog(const QueuedSimLog&) = delete;
  QueuedSimLog& operator=(const QueuedSimLog&) = delete;

  /// The simulator's period now. Realtime-safe when WhenFull::kDrop (a copy into the ring, no
  /// I/O, no allocation); with kWait it sleeps while the ring is full.
  void Row(const Simulator& sim, uint64_t seq, bool lost, std::span<const double> y) noexcept;
  /// Rows dropped because the writer fell behind by a whole ring. Any thread.
  [[nodiscard]] uint64_t dropped() const noexcept;

  /// Rows the ring holds: 8 s of a 1 kHz simulator.
  static constexpr size_t kCapacity = 8192;

 private:
  struct Record {
    double t_s = 0;
    uint64_t seq = 0;
    bool lost = false;
    uint8_t ny = 0, nu = 0, nd = 0, nx = 0;
    double y[kMaxSignals] = {}, u[kMaxSignals] = {}, d[kMaxSignals] = {}, x[control::kMaxStates] = {};
  };
  void Drain();

  SimLog log_;
  WhenFull when_full_;
  std::unique_ptr<rt::SpscRing<Record, kCapacity>> ring_;  // on the heap (4.7 MB); none without a path
  std::atomic<bool> stop_{false};
  std::thread writer_;
};

}  // namespace rotorlab::sim
