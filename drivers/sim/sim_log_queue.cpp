#include "sim_log_queue.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>

namespace rotorlab::sim {

namespace {

uint8_t CopyInto(std::span<const double> from, double* to, size_t capacity) {
  const size_t n = std::min(from.size(), capacity);
  std::copy_n(from.begin(), n, to);
  return static_cast<uint8_t>(n);
}

}  // namespace

QueuedSimLog::QueuedSimLog(const std::string& path, const plants::Plant& plant, WhenFull when_full)
    : log_(path, plant), when_full_(when_full) {
  if (path.empty()) return;
  ring_ = std::make_unique<rt::SpscRing<Record, kCapacity>>();
  writer_ = std::thread([this] {
    // Whatever the creating thread's policy, the writer is an ordinary thread.
    const sched_param normal{};
    (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    while (!stop_.load(std::memory_order_acquire)) {
      Drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    Drain();  // what was pushed before stop_
  });
}

QueuedSimLog::~QueuedSimLog() {
  if (!ring_) return;
  stop_.store(true, std::memory_order_release);
  writer_.join();
}

void QueuedSimLog::Drain() {
  Record r;
  while (ring_->try_pop(r)) {
    log_.Row(r.t_s, r.seq, r.lost, {r.y, r.ny}, {r.u, r.nu}, {r.d, r.nd}, {r.x, r.nx});
  }
}

void QueuedSimLog::Row(const Simulator& sim, uint64_t seq, bool lost, std::span<const double> y) noexcept {
  if (!ring_) return;
  Record r;
  r.t_s = sim.time_s();
  r.seq = seq;
  r.lost = lost;
  r.ny = CopyInto(y, r.y, kMaxSignals);
  r.nu = CopyInto(sim.applied_input(), r.u, kMaxSignals);
  r.nd = CopyInto(sim.disturbance(), r.d, kMaxSignals);
  r.nx = CopyInto(sim.state(), r.x, control::kMaxStates);
  if (when_full_ == WhenFull::kWait) {
    while (ring_->full()) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  (void)ring_->try_push(r);
}

uint64_t QueuedSimLog::dropped() const noexcept { return ring_ ? ring_->dropped() : 0; }

}  // namespace rotorlab::sim
