#include "rotorlab/daemon/executive.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <pthread.h>

#include "rotorlab/common/signals.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/plants/plant_factory.hpp"
#include "rotorlab/rt/periodic_timer.hpp"

namespace rotorlab::daemon {
namespace {


}  // namespace

Executive::Executive(config::Deployment deployment, ExecutiveOptions options) : config_(std::move(deployment)), options_(std::move(options)) {
  try {
    plant_ = plants::MakePlant(config_.rig.plant, config_.plant);
  } catch (const SettingError& e) {
    throw config::PlantSettingError(config_, e);
  }
  config::CheckAgainstPlant(config_, plant_->num_states(), plant_->output_names(), plant_->disturbance_names());
  rig_.rig_name = config_.rig.name;
  rig_.plant = config_.rig.plant;
  rig_.n_y = static_cast<uint32_t>(plant_->num_outputs());
  rig_.n_r = static_cast<uint32_t>(plant_->num_outputs());
  rig_.n_u = static_cast<uint32_t>(plant_->num_inputs());
  rig_.period_s = 1.0 / config_.executive.rate_hz;
  for (size_t i = 0; i < plant_->num_inputs(); ++i) {
    rig_.u_min.push_back(plant_->input_min(i));
    rig_.u_max.push_back(plant_->input_max(i));
  }
  plant_->SafeInput(std::span<double>(safe_u_, rig_.n_u));
  std::copy_n(safe_u_, rig_.n_u, last_u_);
  std::copy(config_.rig.reference.begin(), config_.rig.reference.end(), reference_);  // empty: zeros

  std::string plugin_dir = options_.plugin_dir;
  if (plugin_dir.empty()) plugin_dir = config_.executive.plugin_dir;
  if (plugin_dir.empty()) plugin_dir = DefaultPluginDir();
  const config::ControllerConfig* active = config_.FindController(config_.rig.controller);
  library_ = std::make_unique<PluginLibrary>(plugin_dir, active->plugin);
  controller_ = std::make_unique<ControllerInstance>(*library_, rig_, *active);
  spdlog::info("controller '{}' loaded from {} ({} {})", active->name, library_->path(), library_->table().name, library_->table().version);

  ipc::InitIceoryxRuntime("rotorlabd", config_.rig.name);
  sensor_sub_ = std::make_unique<ipc::IoxSubscriber<ipc::SensorSample>>(config_.rig.name, "SensorSample");
  if (config_.executive.timing != "timer") sensor_sub_->EnableWaiting();
  command_pub_ = std::make_unique<ipc::IoxPublisher<ipc::ActuatorCommand>>(config_.rig.name, "ActuatorCommand");

  const int domain = options_.dds_domain >= 0 ? options_.dds_domain : config_.dds.domain;
  dds_ = std::make_unique<ipc::DdsParticipant>(domain, config_.dds.loopback);
  state_writer_ = std::make_unique<ipc::DdsWriter>(*dds_, &rotorlab_msg_State_desc, ipc::kStateTopic, ipc::TopicQos::kState);
  status_writer_ = std::make_unique<ipc::DdsWriter>(*dds_, &rotorlab_msg_Status_desc, ipc::kStatusTopic, ipc::TopicQos::kStatus);
  command_reader_ = std::make_unique<ipc::DdsReader>(*dds_, &rotorlab_msg_Command_desc, ipc::kCommandTopic, ipc::TopicQos::kCommand);
  reply_writer_ = std::make_unique<ipc::DdsWriter>(*dds_, &rotorlab_msg_CommandReply_desc, ipc::kCommandReplyTopic, ipc::TopicQos::kCommand);
  spdlog::info("rig '{}': {} Hz, DDS domain {}{}", config_.rig.name, config_.executive.rate_hz, domain, config_.dds.loopback ? " (loopback)" : "");
}

Executive::~Executive() = default;

int Executive::Run() {
  start_ns_ = MonotonicNowNs();
  std::thread rt_thread([this] { RtThreadMain(); });
  while (rt_setup_state_.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  spdlog::info("RT thread: {}", rt_summary_);
  if (rt_setup_state_.load() < 0) {
    for (const auto& refusal : rt_report_.Refusals(rt_request_)) spdlog::critical("real-time setup: {}", refusal);
    spdlog::critical("refusing to run without the real-time setup (rt.allow_non_rt = false in {})", config_.path);
    rt_thread.join();
    return 3;
  }
  for (const auto& refusal : rt_report_.Refusals(rt_request_)) spdlog::warn("real-time setup: {} (allowed by rt.allow_non_rt)", refusal);
  std::thread telemetry_thread([this] { TelemetryThreadMain(); });
  std::thread command_thread([this] { CommandThreadMain(); });

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.duration_s);
  while (!TerminationRequested() && !(options_.duration_s > 0 && std::chrono::steady_clock::now() >= deadline)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (TerminationRequested()) spdlog::info("signal {} received: driving the rig to its safe output", TerminationSignal().load());
  stop_.store(true);
  rt_thread.join();
  telemetry_thread.join();
  command_thread.join();
  controller_->Deactivate();
  spdlog::info("stopped after {} cycles ({} overruns)", stats_.cycle.load(), stats_.overruns.load());
  return 0;
}

void Executive::RtThreadMain() {
  pthread_setname_np(pthread_self(), kRtThreadName);  // for ps, perf, and the RT-safety test's guard
  rt_request_.priority = config_.rt.priority;
  rt_request_.cpu = config_.rt.cpu;
  rt_request_.lock_memory = config_.rt.lock_memory;
  rt_request_.prefault_heap_bytes = config_.rt.prefault_heap_kib * 1024;
  rt_report_ = rt::ApplyRtRequest(rt_request_);
  rt_summary_ = rt_report_.Summary();
  // Any refusal (scheduling, affinity, memory locking) is fatal unless the deployment allows it.
  if (!rt_report_.Refusals(rt_request_).empty() && !config_.rt.allow_non_rt) {
    rt_setup_state_.store(-1);
    return;
  }
  stats_.running.store(true);  // before the telemetry thread can start and see it
  rt_setup_state_.store(1);
  RtLoop();
}

void Executive::ServeMailbox(uint64_t cycle) noexcept {
  RtRequestMessage request{};
  if (!mailbox_.TryReceive(request)) return;
  RtReplyMessage reply{cycle, RL_OK};
  switch (request.kind) {
    case RtRequestMessage::kTimingReset:
      timing_.wake_latency.Reset();
      timing_.sample_age.Reset();
      timing_.controller_time.Reset();
      timing_.cycle_time.Reset();
      timing_.reset_cycle.store(cycle, std::memory_order_relaxed);
      break;
  }
  mailbox_.Reply(reply);
}

void Executive::PublishCommand(const double* u, uint64_t for_sample_seq, uint32_t flags) noexcept {
  ipc::ActuatorCommand cmd;
  cmd.seq = ++command_seq_;
  cmd.t_cmd_ns = MonotonicNowNs();
  cmd.for_sample_seq = for_sample_seq;
  cmd.n = rig_.n_u;
  cmd.flags = flags;
  std::copy_n(u, rig_.n_u, cmd.u);
  (void)command_pub_->Publish(cmd);
}

void Executive::RtLoop() noexcept {
  const auto period_ns = static_cast<int64_t>(std::llround(1e9 / config_.executive.rate_hz));
  const auto stale_after_ns = static_cast<int64_t>(config_.executive.sensor_timeout_ms * 1e6);
  const uint32_t n_y = rig_.n_y, n_u = rig_.n_u, n_r = rig_.n_r;
  // Timing modes (design.md §1): timer = own absolute deadlines; sensor = a cycle per arriving
  // sample (or per timeout, which is a missed sample); lockstep = a cycle per sample and nothing
  // else, on the simulator's time, so that a run is reproducible.
  const bool timer_mode = config_.executive.timing == "timer";
  const bool lockstep = config_.executive.timing == "lockstep";
  rt::PeriodicTimer timer(period_ns);
  ipc::SensorSample sample;
  uint64_t last_seq = 0;
  int64_t last_fresh_ns = 0;
  bool have_sample = false;
  bool active = false;
  int64_t prev_wake_ns = 0;
  uint64_t cycle = 0;
  uint64_t missed_samples = 0;
  timer.Start();

  while (!stop_.load(std::memory_order_relaxed)) {
    rt::WakeInfo wake{};
    if (timer_mode) {
      wake = timer.Wait();
    } else {
      const bool arrived = sensor_sub_->WaitForData(lockstep ? 50'000'000 : stale_after_ns);
      if (!arrived) {
        if (lockstep) continue;  // time stands still until the simulator publishes
        ++missed_samples;        // sensor mode: no sample within the timeout
        stats_.missed.store(missed_samples, std::memory_order_relaxed);
      }
      wake.woke_ns = MonotonicNowNs();
    }
    ++cycle;
    // 0. A request from the command thread takes effect here, at the cycle boundary.
    ServeMailbox(cycle);
    // 1. The newest sample; fresh only if its sequence number advanced (a still rig repeats values).
    if (sensor_sub_->TakeNewest(sample) && sample.seq != last_seq && sample.n >= n_y) {
      last_seq = sample.seq;
      last_fresh_ns = wake.woke_ns;
      have_sample = true;
      stats_.sensor_samples.store(stats_.sensor_samples.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } else if (lockstep) {
      continue;  // nothing new (a repeated wake-up): no cycle, no command
    }
    // In lockstep the loop runs on the simulator's clock: the sample's time, the nominal period.
    const int64_t t_ns = lockstep ? sample.t_sample_ns : wake.woke_ns - start_ns_;
    const bool stale = !have_sample || (!lockstep && wake.woke_ns - last_fresh_ns > stale_after_ns);
    bool finite_y = true;
    for (uint32_t i = 0; i < n_y; ++i) finite_y = finite_y && std::isfinite(sample.y[i]);

    // 2. Controller, or the safe output when the sensor data cannot be trusted.
    double u[ipc::kMaxChannels];
    Safety safety = Safety::kOk;
    if (stale || !finite_y) {
      safety = !have_sample ? Safety::kWaitingForSensor : stale ? Safety::kSensorStale : Safety::kSensorInvalid;
      std::copy_n(safe_u_, n_u, u);
      active = false;  // re-activate (bumpless) once samples are fresh again
      stats_.stale_cycles.store(stats_.stale_cycles.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } else {
      if (!active) {
        const rl_seed seed{sample.y, reference_, last_u_};
        active = controller_->Activate(seed) == RL_OK;
      }
      const double nominal_s = 1e-9 * static_cast<double>(period_ns);
      const double measured_s = prev_wake_ns > 0 && !lockstep ? 1e-9 * static_cast<double>(wake.woke_ns - prev_wake_ns) : nominal_s;
      // dt clamped before the math (style.md habit 11): a late wake-up must not kick the integrators.
      const rl_update_in in{cycle, NsToSeconds(t_ns), nominal_s, std::clamp(measured_s, 0.5 * nominal_s, 2.0 * nominal_s),
                            sample.y, reference_};
      rl_update_out out{u};
      const int64_t controller_start_ns = MonotonicNowNs();
      const rl_status st = active ? controller_->Update(in, out) : RL_ERR_INTERNAL;
      timing_.controller_time.Record(MonotonicNowNs() - controller_start_ns);
      bool finite_u = st == RL_OK;
      for (uint32_t i = 0; i < n_u; ++i) finite_u = finite_u && std::isfinite(u[i]);
      if (!finite_u) {
        safety = Safety::kControllerFault;
        std::copy_n(safe_u_, n_u, u);
        active = false;
      }
    }
    // 3. Safety envelope: actuator limits.
    for (uint32_t i = 0; i < n_u; ++i) u[i] = std::clamp(u[i], rig_.u_min[i], rig_.u_max[i]);

    // 4. Publish.
    PublishCommand(u, last_seq, safety == Safety::kOk ? ipc::kCommandNone : ipc::kCommandSafe);
    std::copy_n(u, n_u, last_u_);

    // 5. Telemetry record (drop and count when the ring is full).
    TelemetryRecord rec;
    rec.cycle = cycle;
    rec.t_ns = t_ns;
    rec.n_y = static_cast<uint8_t>(n_y);
    rec.n_r = static_cast<uint8_t>(n_r);
    rec.n_u = static_cast<uint8_t>(n_u);
    rec.safety = safety;
    std::copy_n(sample.y, n_y, rec.y);
    std::copy_n(reference_, n_r, rec.r);
    std::copy_n(u, n_u, rec.u);
    (void)ring_.try_push(rec);

    // 6. Timing. Lockstep runs on simulated time: its wake-ups have no deadline and its samples
    // carry simulated timestamps, so only the work is measured there.
    const int64_t end_ns = MonotonicNowNs();
    if (timer_mode) timing_.wake_latency.Record(wake.wake_latency_ns);
    else if (!lockstep) timing_.wake_latency.Record(wake.woke_ns - sample.t_sample_ns);
    if (!lockstep && have_sample) timing_.sample_age.Record(wake.woke_ns - sample.t_sample_ns);
    timing_.cycle_time.Record(end_ns - wake.woke_ns);
    stats_.cycle.store(cycle, std::memory_order_relaxed);
    stats_.overruns.store(timer.overruns(), std::memory_order_relaxed);
    if (timer_mode) stats_.missed.store(timer.missed_boundaries(), std::memory_order_relaxed);
    stats_.safety.store(static_cast<uint8_t>(safety), std::memory_order_relaxed);
    prev_wake_ns = wake.woke_ns;
  }
  // Stopping: the rig's safe output, marked final, so the driver knows no command follows.
  PublishCommand(safe_u_, last_seq, ipc::kCommandSafe | ipc::kCommandFinal);
  stats_.running.store(false, std::memory_order_relaxed);
}

}  // namespace rotorlab::daemon
