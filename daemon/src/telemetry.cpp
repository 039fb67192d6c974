// The telemetry thread: drains the RT ring, publishes decimated State and periodic Status.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "rotorlab/common/logging.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/daemon/executive.hpp"

namespace rotorlab::daemon {

const char* SafetyName(Safety s) noexcept {
  switch (s) {
    case Safety::kOk: return "ok";
    case Safety::kWaitingForSensor: return "waiting_for_sensor";
    case Safety::kSensorStale: return "sensor_stale";
    case Safety::kFault: return "fault";
  }
  return "unknown";
}

void Executive::TelemetryThreadMain() {
  const int decimation = config_.telemetry.state_decimation;
  const auto status_period = std::chrono::duration<double, std::milli>(config_.telemetry.status_period_ms);
  auto next_status = std::chrono::steady_clock::now();
  Safety last_safety = Safety::kWaitingForSensor;
  logging::RepeatLimiter transitions(20, std::chrono::seconds(10));

  auto publish_status = [&](const char* mode) {
    rotorlab_msg_Status st{};
    ipc::CopyString(st.rig, config_.rig.name);
    ipc::CopyString(st.mode, mode);
    ipc::CopyString(st.controller, names_[active_slot_.load(std::memory_order_acquire)].data());
    const uint32_t candidate = candidate_slot_.load(std::memory_order_acquire);
    ipc::CopyString(st.candidate, candidate == kNoSlot ? "" : names_[candidate].data());
    st.param_version = param_version_.load();
    st.swaps = stats_.swaps.load();
    st.rollbacks = stats_.rollbacks.load();
    ipc::CopyString(st.fault, FaultName(static_cast<Fault>(last_reason_.load())));
    ipc::CopyString(st.safety, SafetyName(static_cast<Safety>(stats_.safety.load())));
    st.cycle = stats_.cycle.load();
    st.uptime_s = NsToSeconds(MonotonicNowNs() - start_ns_);
    st.rate_hz = config_.executive.rate_hz;
    ipc::CopyString(st.rt, rt_summary_);
    auto fill = [](rotorlab_msg_Percentiles& out, const rt::LatencyHistogram& h) {
      const rt::Percentiles p = h.Snapshot();
      out.p50 = 1e-3 * static_cast<double>(p.p50_ns);
      out.p99 = 1e-3 * static_cast<double>(p.p99_ns);
      out.p999 = 1e-3 * static_cast<double>(p.p999_ns);
      out.max = 1e-3 * static_cast<double>(p.max_ns);
      out.count = p.count;
    };
    fill(st.timing.wake_latency_us, timing_.wake_latency);
    fill(st.timing.sample_age_us, timing_.sample_age);
    fill(st.timing.controller_time_us, timing_.controller_time);
    fill(st.timing.cycle_time_us, timing_.cycle_time);
    st.timing.overruns = stats_.overruns.load();
    st.timing.missed = stats_.missed.load();
    st.timing.reset_cycle = timing_.reset_cycle.load();
    st.sensor_samples = stats_.sensor_samples.load();
    st.stale_cycles = stats_.stale_cycles.load();
    st.telemetry_dropped = ring_.dropped();
    ipc::CopyString(st.config_hash, config_.hash);
    st.state_decimation = config_.telemetry.publish_state ? static_cast<uint32_t>(decimation) : 0;
    st.status_period_s = 1e-3 * config_.telemetry.status_period_ms;
    ipc::CopyString(st.outputs, signal_labels_.outputs);
    ipc::CopyString(st.inputs, signal_labels_.inputs);
    st.events = event_log_->count();
    st.events_dropped = rt_events_dropped_.load(std::memory_order_relaxed);
    ipc::CopyString(st.controllers, signal_labels_.controllers);
    {
      std::lock_guard lock(fault_mutex_);
      ipc::CopyString(st.latched_fault, FaultName(latched_view_.fault));
      st.latched_cycle = latched_view_.cycle;
      ipc::CopyString(st.latched_detail, latched_view_.fault == Fault::kNone ? std::string() : Describe(latched_view_));
      st.faults = faults_total_;
    }
    (void)status_writer_->Write(&st);
  };

  TelemetryRecord rec;
  while (true) {
    const bool rt_done = stop_.load() && !stats_.running.load();
    while (ring_.try_pop(rec)) {
      if (rec.safety != last_safety) {
        // Transitions are logged here, never on the RT thread; a flapping sensor (an intermittent
        // fault) would otherwise fill the journal, so at most 20 per 10 s, the rest counted.
        uint64_t suppressed = 0;
        if (transitions.Allow("safety", &suppressed)) {
          const std::string note = suppressed > 0 ? " (" + std::to_string(suppressed) + " more transitions not logged)" : "";
          if (rec.safety == Safety::kOk) event_log_->Report(Severity::kInfo, "safety", rec.cycle, "sensor data fresh, controller active" + note);
          else {
            const std::string since = rec.fresh_cycle > 0 ? " (last fresh sensor sample at cycle " + std::to_string(rec.fresh_cycle) + ")" : "";
            event_log_->Report(Severity::kWarning, "safety", rec.cycle, std::string(SafetyName(rec.safety)) + " -> safe output" + since + note);
          }
        }
        last_safety = rec.safety;
      }
      if (!config_.telemetry.publish_state || rec.cycle % static_cast<uint64_t>(decimation) != 0) continue;
      rotorlab_msg_State s{};
      ipc::CopyString(s.rig, config_.rig.name);
      s.cycle = rec.cycle;
      s.t = NsToSeconds(rec.t_ns);
      ipc::BindSequence(s.y, rec.y, rec.n_y);
      ipc::BindSequence(s.r, rec.r, rec.n_r);
      ipc::BindSequence(s.u, rec.u, rec.n_u);
      ipc::CopyString(s.controller, names_[rec.controller_slot % kSlots].data());
      (void)state_writer_->Write(&s);
    }
    if (std::chrono::steady_clock::now() >= next_status) {
      publish_status("running");
      next_status += std::chrono::duration_cast<std::chrono::steady_clock::duration>(status_period);
    }
    if (rt_done) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  publish_status("stopped");
  if (ring_.dropped() > 0) event_log_->Report(Severity::kWarning, "telemetry", stats_.cycle.load(), fmt::format("telemetry ring dropped {} records", ring_.dropped()));
}

}  // namespace rotorlab::daemon
