#include "rotorlab/daemon/control_loop.hpp"

#include <algorithm>
#include <cmath>

#include "rotorlab/common/time.hpp"
#include "rotorlab/daemon/loop_clock.hpp"
#include "rotorlab/rt/periodic_timer.hpp"

namespace rotorlab::daemon {

ControlLoop::ControlLoop(const host::RigShape& rig, LoopSettings settings, SensorSource& sensor, CommandSink& commands, SafetySupervisor& supervisor,
                         SwapEngine& engine, RequestPort& requests, ExcitationSchedule& excitation, RtEventQueue& events, LoopOutputs outputs,
                         const double* safe_u, const double* reference)
    : rig_(rig),
      settings_(settings),
      sensor_(sensor),
      commands_(commands),
      supervisor_(supervisor),
      engine_(engine),
      requests_(requests),
      excitation_(&excitation),
      events_(events),
      out_(outputs),
      reference_(reference, rig.n_r) {
  std::copy_n(safe_u, rig_.n_u, safe_u_);
  std::copy_n(safe_u, rig_.n_u, last_u_);
}

void ControlLoop::Run(int64_t start_ns, const std::atomic<bool>& stop) noexcept {
  const auto period_ns = static_cast<int64_t>(std::llround(1e9 / settings_.rate_hz));
  switch (settings_.timing) {
    case config::Timing::kTimer: {
      TimerClock clock(period_ns);
      RunWith(clock, period_ns, start_ns, stop);
      return;
    }
    case config::Timing::kSensor: {
      SensorClock clock(settings_.sensor_timeout_ns);
      RunWith(clock, period_ns, start_ns, stop);
      return;
    }
    case config::Timing::kLockstep: {
      LockstepClock clock;
      RunWith(clock, period_ns, start_ns, stop);
      return;
    }
  }
}

void ControlLoop::Publish(const double* u, uint64_t for_sample_seq, uint32_t flags) noexcept {
  ipc::ActuatorCommand cmd;
  cmd.seq = ++command_seq_;
  cmd.t_cmd_ns = MonotonicNowNs();
  cmd.for_sample_seq = for_sample_seq;
  cmd.n = rig_.n_u;
  cmd.flags = flags;
  std::copy_n(u, rig_.n_u, cmd.u);
  (void)commands_.Publish(cmd);
}

void ControlLoop::Serve(uint64_t cycle) noexcept {
  if (engine_.busy()) return;  // one request at a time; a shadow phase spans cycles
  RtRequest request;
  if (!requests_.Next(cycle, &request)) return;
  RtReply reply;
  reply.effective_cycle = cycle;
  switch (request.kind) {
    case RtRequest::Kind::kTimingReset:
      out_.timing.wake_latency.Reset();
      out_.timing.sample_age.Reset();
      out_.timing.controller_time.Reset();
      out_.timing.cycle_time.Reset();
      out_.timing.reset_cycle.store(cycle, std::memory_order_relaxed);
      requests_.Answer(cycle, reply);
      return;
    case RtRequest::Kind::kReference:
      reference_.Set(cycle, request.values, std::min(request.n_values, rig_.n_r), static_cast<uint64_t>(std::llround(request.ramp_s * settings_.rate_hz)));
      requests_.Answer(cycle, reply);
      return;
    case RtRequest::Kind::kExcite:
      // From this cycle on, the command's entries instead of whatever excited before.
      excitation_ = request.excitation;
      excitation_base_ = cycle - 1;
      requests_.Answer(cycle, reply);
      return;
    case RtRequest::Kind::kSwap:
    case RtRequest::Kind::kShadow:
    case RtRequest::Kind::kParams:
    case RtRequest::Kind::kReset: engine_.Begin(cycle, request, sensor_fresh_); return;
  }
}

template <typename Clock>
void ControlLoop::RunWith(Clock& clock, int64_t period_ns, int64_t start_ns, const std::atomic<bool>& stop) noexcept {
  const int64_t stale_after_ns = settings_.sensor_timeout_ns;
  const uint32_t n_y = rig_.n_y, n_u = rig_.n_u, n_r = rig_.n_r;
  const bool lossless_wait = Clock::kSimulatedTime && settings_.lossless_telemetry;
  ipc::SensorSample sample;
  uint64_t last_seq = 0;
  int64_t last_fresh_ns = 0;
  uint64_t last_fresh_cycle = 0;
  bool have_sample = false;
  int64_t prev_wake_ns = 0;
  uint64_t cycle = 0;
  clock.Start();

  while (!stop.load(std::memory_order_relaxed)) {
    CycleWake wake;
    if (!clock.Wait(sensor_, &wake)) continue;
    // 1. The newest sample; fresh only if its sequence number advanced (a still rig repeats values).
    const bool fresh = sensor_.TakeNewest(sample) && sample.seq != last_seq && sample.n >= n_y;
    if (fresh) {
      last_seq = sample.seq;
      last_fresh_ns = wake.woke_ns;
      last_fresh_cycle = cycle + 1;  // this cycle's number, counted below
      have_sample = true;
      out_.stats.sensor_samples.store(out_.stats.sensor_samples.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } else if (Clock::kCycleNeedsFreshSample) {
      continue;
    }
    ++cycle;
    // 2. A request from the command side takes effect here, at the cycle boundary.
    events_.Flush();
    Serve(cycle);
    reference_.Advance(cycle, n_r);
    const double* reference = reference_.values();
    const int64_t t_ns = Clock::kSimulatedTime ? sample.t_sample_ns : wake.woke_ns - start_ns;
    // 3. The supervisor judges the measurement: its age (by sequence number), finiteness, envelope
    // and rate. On simulated time, time stands still between samples: a sample is never old.
    const int64_t age_ns = have_sample && !Clock::kSimulatedTime ? wake.woke_ns - last_fresh_ns : 0;
    const SafetySupervisor::SensorVerdict verdict = supervisor_.CheckSensor(cycle, have_sample, fresh, age_ns, sample.y, sample.t_sample_ns);
    sensor_fresh_ = have_sample && age_ns <= stale_after_ns;

    // 4. Controller, or the safe output when the sensor data or the controller cannot be trusted.
    double u[ipc::kMaxChannels];
    Safety safety = Safety::kOk;
    if (verdict == SafetySupervisor::SensorVerdict::kWaiting || verdict == SafetySupervisor::SensorVerdict::kStale) {
      safety = verdict == SafetySupervisor::SensorVerdict::kWaiting ? Safety::kWaitingForSensor : Safety::kSensorStale;
      std::copy_n(safe_u_, n_u, u);
      engine_.Hold(cycle, false);
      out_.stats.stale_cycles.store(out_.stats.stale_cycles.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } else if (supervisor_.latched()) {
      safety = Safety::kFault;
      std::copy_n(safe_u_, n_u, u);
      engine_.Hold(cycle, true);
      if (!fresh) out_.stats.stale_cycles.store(out_.stats.stale_cycles.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } else {
      const double nominal_s = 1e-9 * static_cast<double>(period_ns);
      const double measured_s = prev_wake_ns > 0 && !Clock::kSimulatedTime ? 1e-9 * static_cast<double>(wake.woke_ns - prev_wake_ns) : nominal_s;
      // dt clamped before the math: a late wake-up must not kick the integrators.
      const rl_update_in in{cycle, NsToSeconds(t_ns), nominal_s, std::clamp(measured_s, 0.5 * nominal_s, 2.0 * nominal_s), sample.y, reference};
      if (!engine_.Step(cycle, in, last_u_, u)) {
        safety = Safety::kFault;
        std::copy_n(safe_u_, n_u, u);
      } else {
        (void)excitation_->Apply(cycle - excitation_base_, u);
      }
    }
    // A fault latched this cycle (by the sensor check or the controller's): to the event log.
    if (supervisor_.faults_latched() != faults_reported_) {
      faults_reported_ = supervisor_.faults_latched();
      RtEvent e;
      e.kind = RtEvent::Kind::kFault;
      e.cycle = cycle;
      e.fault = supervisor_.latched_fault();
      events_.Post(e);
    }
    // 5. Actuator limits, then the command.
    for (uint32_t i = 0; i < n_u; ++i) u[i] = std::clamp(u[i], rig_.u_min[i], rig_.u_max[i]);
    Publish(u, last_seq, safety == Safety::kOk ? ipc::kCommandNone : ipc::kCommandSafe);
    std::copy_n(u, n_u, last_u_);

    // 6. Telemetry record (dropped and counted when the ring is full).
    TelemetryRecord rec;
    rec.cycle = cycle;
    rec.fresh_cycle = last_fresh_cycle;
    rec.t_ns = t_ns;
    rec.n_y = static_cast<uint8_t>(n_y);
    rec.n_r = static_cast<uint8_t>(n_r);
    rec.n_u = static_cast<uint8_t>(n_u);
    rec.safety = safety;
    rec.controller_slot = static_cast<uint8_t>(engine_.active_slot());
    std::copy_n(sample.y, n_y, rec.y);
    std::copy_n(reference, n_r, rec.r);
    std::copy_n(u, n_u, rec.u);
    // The cycle ends here (sample in, command out, record made); State is stamped with it.
    const int64_t end_ns = MonotonicNowNs();
    rec.pushed_ns = end_ns - start_ns;
    // Lossless telemetry on simulated time: time stands still while the telemetry thread catches
    // up, so an experiment's record has every cycle.
    while (lossless_wait && out_.ring.full() && !stop.load(std::memory_order_relaxed)) rt::SleepUntilNs(MonotonicNowNs() + 20'000);
    (void)out_.ring.try_push(rec);

    // 7. Timing and counters.
    clock.RecordWake(out_.timing, wake, sample.t_sample_ns);
    if (!Clock::kSimulatedTime && have_sample) out_.timing.sample_age.Record(wake.woke_ns - sample.t_sample_ns);
    out_.timing.cycle_time.Record(end_ns - wake.woke_ns);
    out_.stats.cycle.store(cycle, std::memory_order_relaxed);
    out_.stats.commands.store(command_seq_, std::memory_order_relaxed);
    out_.stats.overruns.store(clock.overruns(), std::memory_order_relaxed);
    out_.stats.missed.store(clock.missed(), std::memory_order_relaxed);
    out_.stats.safety.store(static_cast<uint8_t>(safety), std::memory_order_relaxed);
    prev_wake_ns = wake.woke_ns;
  }
  // Stopping: the rig's safe output, marked final, so the driver knows no command follows. Any
  // candidate or warm previous controller goes back for destruction.
  Publish(safe_u_, last_seq, ipc::kCommandSafe | ipc::kCommandFinal);
  engine_.Stop(cycle);
  events_.Flush();
  out_.stats.running.store(false, std::memory_order_relaxed);
}

}  // namespace rotorlab::daemon
