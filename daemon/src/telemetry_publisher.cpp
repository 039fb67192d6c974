#include "rotorlab/daemon/telemetry_publisher.hpp"

#include <spdlog/spdlog.h>
#include <sys/prctl.h>

#include <chrono>
#include <thread>

#include "rotorlab/common/logging.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/daemon/state_pacer.hpp"
#include "rotorlab/protocol/verbs.hpp"
#include "rotorlab/rt/periodic_timer.hpp"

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

TelemetryPublisher::TelemetryPublisher(const config::Deployment& deployment, SignalLabels labels, ipc::DdsParticipant& dds, TelemetryRing& ring,
                                       const LoopStats& stats, const LoopTiming& timing, const ControllerNames& names, EventLog& log,
                                       std::function<StatusSnapshot()> snapshot, LatestState& latest)
    : config_(deployment),
      labels_(std::move(labels)),
      ring_(ring),
      stats_(stats),
      timing_(timing),
      names_(names),
      log_(log),
      snapshot_(std::move(snapshot)),
      latest_(latest),
      state_writer_(dds, &rotorlab_msg_State_desc, ipc::kStateTopic, deployment.telemetry.lossless ? ipc::TopicQos::kStateLossless : ipc::TopicQos::kState),
      // Status is the rig's heartbeat: offered deadline twice its period (at most 1 s, see the
      // config's range), so that a monitor requesting ipc::kMonitorDeadlineS matches every rig.
      status_writer_(dds, &rotorlab_msg_Status_desc, ipc::kStatusTopic, ipc::TopicQos::kStatus, ipc::QosExtras::Deadline(2e-3 * deployment.telemetry.status_period_ms)) {}

void TelemetryPublisher::PublishStatus(const char* mode, int64_t start_ns) {
  const StatusSnapshot snap = snapshot_();
  rotorlab_msg_Status st{};
  ipc::CopyString(st.rig, config_.rig.name);
  ipc::CopyString(st.mode, mode);
  ipc::CopyString(st.controller, names_.active());
  ipc::CopyString(st.candidate, names_.candidate());
  st.param_version = snap.param_version;
  st.swaps = stats_.swaps.load();
  st.rollbacks = stats_.rollbacks.load();
  ipc::CopyString(st.fault, FaultName(snap.last_rollback_reason));
  ipc::CopyString(st.safety, SafetyName(static_cast<Safety>(stats_.safety.load())));
  st.cycle = stats_.cycle.load();
  st.uptime_s = NsToSeconds(MonotonicNowNs() - start_ns);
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
  st.state_decimation = config_.telemetry.publish_state ? static_cast<uint32_t>(config_.telemetry.state_decimation) : 0;
  st.status_period_s = 1e-3 * config_.telemetry.status_period_ms;
  ipc::CopyString(st.outputs, labels_.outputs);
  ipc::CopyString(st.inputs, labels_.inputs);
  ipc::CopyString(st.envelope, labels_.envelope);
  st.events = snap.events;
  st.events_dropped = snap.events_dropped;
  ipc::CopyString(st.controllers, labels_.controllers);
  const FaultRecord& latched = snap.faults.latched;
  ipc::CopyString(st.latched_fault, FaultName(latched.fault));
  st.latched_cycle = latched.cycle;
  ipc::CopyString(st.latched_detail, latched.fault == Fault::kNone ? std::string() : Describe(latched));
  st.faults = snap.faults.total;
  (void)status_writer_.Write(&st);
}

void TelemetryPublisher::Run(const std::atomic<bool>& stop, int64_t start_ns) {
  const auto decimation = static_cast<uint64_t>(config_.telemetry.state_decimation);
  const int64_t status_period_ns = static_cast<int64_t>(1e6 * config_.telemetry.status_period_ms);
  int64_t next_status_ns = MonotonicNowNs();
  Safety last_safety = Safety::kWaitingForSensor;
  logging::RepeatLimiter transitions(20, std::chrono::seconds(10));

  // Lossless (lockstep experiments): a State written before this writer has matched the
  // recorder's reader never reaches it, and the recorder may see the writer first (discovery has
  // two halves). So nothing leaves the ring until a reader has matched (at most 10 s); meanwhile
  // the RT loop waits on the full ring, as lossless telemetry does whenever the ring fills. Only a
  // reader tagged with this rig (the experiment's recorder) releases the hold: another experiment's
  // recorder and an untagged monitor on the same domain (another test, a web station) are not it,
  // and releasing on them lost the cycles written before our recorder matched.
  bool reader_matched = !config_.telemetry.lossless;
  const bool simulated_time = config_.executive.timing == config::Timing::kLockstep;
  // On the wall clock, wake for each State as it is due (StatePacer); on simulated time cycles
  // come as fast as the simulator runs, and the ring is drained in batches.
  const bool paced = !simulated_time && config_.telemetry.publish_state;
  // Its sleeps end when asked, not up to 50 µs later (a normal thread's default timer slack).
  if (paced) (void)prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  StatePacer pacer(static_cast<int64_t>(static_cast<double>(decimation) * 1e9 / config_.executive.rate_hz));
  const int64_t realtime_offset_ns = RealtimeNowNs() - MonotonicNowNs();  // start_ns is CLOCK_MONOTONIC
  const int64_t hold_until_ns = MonotonicNowNs() + 10'000'000'000;
  const std::string own_tag = protocol::RigEndpointTag(config_.rig.name);
  TelemetryRecord rec;
  while (true) {
    const bool rt_done = stop.load() && !stats_.running.load();
    if (!reader_matched) {
      reader_matched = rt_done || MonotonicNowNs() >= hold_until_ns ||
                       (state_writer_.MatchedReaders() > 0 && state_writer_.MatchedReadersWith(own_tag) > 0);
    }
    bool took = false;
    bool published = false;
    while (reader_matched && ring_.try_pop(rec)) {
      if (rec.fresh_cycle > 0) took = true;
      if (rec.safety != last_safety) {
        // Transitions are logged here, never on the RT thread; a flapping sensor (an intermittent
        // fault) would otherwise fill the journal, so at most 20 per 10 s, the rest counted.
        uint64_t suppressed = 0;
        if (transitions.Allow("safety", &suppressed)) {
          const std::string note = suppressed > 0 ? " (" + std::to_string(suppressed) + " more transitions not logged)" : "";
          if (rec.safety == Safety::kOk) {
            log_.Report(Severity::kInfo, "safety", rec.cycle, "sensor data fresh, controller active" + note);
          } else {
            const std::string since = rec.fresh_cycle > 0 ? " (last fresh sensor sample at cycle " + std::to_string(rec.fresh_cycle) + ")" : "";
            log_.Report(Severity::kWarning, "safety", rec.cycle, std::string(SafetyName(rec.safety)) + " -> safe output" + since + note);
          }
        }
        last_safety = rec.safety;
      }
      if (!config_.telemetry.publish_state || rec.cycle % decimation != 0) continue;
      rotorlab_msg_State s{};
      ipc::CopyString(s.rig, config_.rig.name);
      s.cycle = rec.cycle;
      s.t = NsToSeconds(rec.t_ns);
      ipc::BindSequence(s.y, rec.y, rec.n_y);
      ipc::BindSequence(s.r, rec.r, rec.n_r);
      ipc::BindSequence(s.u, rec.u, rec.n_u);
      ipc::CopyString(s.controller, names_.Name(rec.controller_slot));
      // Its source timestamp is when the RT thread pushed the record (the end of its cycle), so
      // that a reader sees the path's age (the ring, this thread, DDS); simulated time (lockstep)
      // has no wall clock.
      if (simulated_time) (void)state_writer_.Write(&s);
      else (void)state_writer_.WriteAt(&s, start_ns + rec.pushed_ns + realtime_offset_ns);
      pacer.Published(start_ns + rec.pushed_ns);
      published = true;
    }
    if (took) latest_.Set(rec);  // the batch's last record; fresh_cycle > 0 for all after the first fresh one
    int64_t now_ns = MonotonicNowNs();
    if (now_ns >= next_status_ns) {
      PublishStatus("running", start_ns);
      next_status_ns += status_period_ns;
      now_ns = MonotonicNowNs();
    }
    if (rt_done) break;
    if (!paced || !reader_matched) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    } else if (!published && pacer.ShouldPoll(now_ns)) {
      std::this_thread::yield();  // the due record is a few microseconds away
    } else {
      rt::SleepUntilNs(std::min(pacer.WakeAtNs(now_ns), std::max(next_status_ns, now_ns)));
    }
  }
  PublishStatus("stopped", start_ns);
  if (ring_.dropped() > 0) log_.Report(Severity::kWarning, "telemetry", stats_.cycle.load(), fmt::format("telemetry ring dropped {} records", ring_.dropped()));
}

}  // namespace rotorlab::daemon
