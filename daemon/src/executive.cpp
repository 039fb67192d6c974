#include "rotorlab/daemon/executive.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <thread>

#include "rotorlab/common/signals.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/daemon/service_supervisor.hpp"
#include "rotorlab/plants/deployment_plant.hpp"
#include "rotorlab/rt/crash_guard.hpp"

namespace rotorlab::daemon {
namespace {

std::string Join(const std::vector<std::string>& labels) {
  std::string out;
  for (const auto& l : labels) out += (out.empty() ? "" : ",") + l;
  return out;
}

}  // namespace

Executive::Executive(config::Deployment deployment, ExecutiveOptions options)
    : options_(std::move(options)), core_(std::move(deployment), options_.plugin_dir) {
  if (!config_.schedule.empty()) spdlog::info("schedule: {} timed actions", config_.schedule.size());
  for (const auto& e : config_.excitation) {
    spdlog::info("excitation: {} on '{}' from {} s for {} s, amplitude {}{}", control::ExcitationKindName(e.signal.kind), e.channel, e.t_s,
                 e.signal.duration_s, e.signal.amplitude, e.open_loop ? ", open loop" : "");
  }
  const host::ControllerInstance& initial = core_.initial_controller();
  spdlog::info("controller '{}' loaded from {} ({} {})", initial.name(), initial.library_path(), initial.table().name, initial.table().version);

  ipc::InitIceoryxRuntime("rotorlabd", config_.rig.name);
  sensor_ = std::make_unique<IoxSensorSource>(config_.rig.name, config_.executive.timing != config::Timing::kTimer);
  commands_ = std::make_unique<IoxCommandSink>(config_.rig.name);
  loop_ = core_.MakeLoop(LoopSettingsOf(config_), *sensor_, *commands_);

  const int domain = options_.dds_domain >= 0 ? options_.dds_domain : config_.dds.domain;
  dds_ = std::make_unique<ipc::DdsParticipant>(domain, config_.dds.loopback, config_.dds.identity);
  event_writer_ = std::make_unique<ipc::DdsWriter>(*dds_, &rotorlab_msg_Event_desc, ipc::kEventTopic, ipc::TopicQos::kEvent);
  event_log_ = std::make_unique<EventLog>(config_.rig.name, event_writer_.get());
  service_ = std::make_unique<CommandService>(config_, core_.store(), core_.names(), core_.mailbox(), core_.events(), *event_log_, core_.stats(), stop_,
                                              latest_);
  listener_ = std::make_unique<CommandListener>(config_, *dds_, *service_, *event_log_, core_.stats());
  std::vector<std::string> controller_names;
  for (const auto& c : config_.controllers) controller_names.push_back(c.name);
  const plants::Plant& plant = core_.plant();
  SignalLabels labels{Join(plants::OutputLabels(plant)), Join(plants::InputLabels(plant)), Join(controller_names),
                      config::EnvelopeText(config_.rig, plants::OutputLabels(plant))};
  telemetry_ = std::make_unique<TelemetryPublisher>(config_, std::move(labels), *dds_, core_.ring(), core_.stats(), core_.timing(), core_.names(), *event_log_, [this] {
    StatusSnapshot s;
    s.param_version = service_->param_version();
    s.last_rollback_reason = service_->last_rollback_reason();
    s.faults = service_->fault_view();
    s.events = event_log_->count();
    s.events_dropped = core_.events().dropped();
    return s;
  }, latest_);

  std::string transport = config_.dds.loopback ? " (loopback)" : "";
  if (!config_.dds.identity.empty()) transport += ", DDS Security as " + config_.dds.identity;
  if (!config_.commands.dds) transport += ", no commands over DDS";
  if (!config_.commands.local_socket.empty()) transport += ", commands on " + config_.commands.local_socket;
  event_log_->Report(Severity::kInfo, "start", 0,
                     fmt::format("rig '{}': {} Hz, DDS domain {}{}, controller '{}' ({} {}), config {}", config_.rig.name, config_.executive.rate_hz, domain,
                                 transport, initial.name(), initial.table().name, initial.table().version, config_.hash));
}

Executive::~Executive() = default;

std::string Executive::ServiceStatus() const {
  const auto safety = static_cast<Safety>(core_.stats().safety.load());
  std::string line = "rig '" + config_.rig.name + "': controller '" + active_controller() + "', cycle " + std::to_string(core_.stats().cycle.load()) + ", ";
  line += safety == Safety::kOk ? "running" : std::string(SafetyName(safety)) + " (safe output)";
  return line;
}

void Executive::RtThreadMain() {
  pthread_setname_np(pthread_self(), kRtThreadName);  // for ps, perf, and the RT-safety test's guard
  rt_request_.priority = config_.rt.priority;
  rt_request_.cpu = config_.rt.cpu;
  rt_request_.lock_memory = config_.rt.lock_memory;
  rt_request_.prefault_heap_bytes = config_.rt.prefault_heap_kib * 1024;
  rt_report_ = rt::ApplyRtRequest(rt_request_);
  // Any refusal (scheduling, affinity, memory locking) is fatal unless the deployment allows it.
  if (!rt_report_.Refusals(rt_request_).empty() && !config_.rt.allow_non_rt) {
    rt_setup_state_.store(-1);
    return;
  }
  try {
    rt::PrepareGuardedThread();  // the alternate signal stack, faulted in before the loop
  } catch (const std::exception&) {
    // Without it a controller's stack overflow cannot be caught; every other crash still is.
  }
  core_.stats().running.store(true);  // before the telemetry thread can start and see it
  rt_setup_state_.store(1);
  loop_->Run(start_ns_, stop_);
}

int Executive::Run() {
  start_ns_ = MonotonicNowNs();
  event_log_->SetStart(start_ns_);
  // SIGINT, SIGTERM and SIGHUP go to this thread only: the workers start with them blocked, so no
  // handler ever interrupts the RT thread's sleep or wait.
  sigset_t handled, previous;
  sigemptyset(&handled);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&handled, sig);
  pthread_sigmask(SIG_BLOCK, &handled, &previous);
  rt::InstallCrashGuard();  // a crashing or hanging controller is caught on the RT thread
  std::thread rt_thread([this] { RtThreadMain(); });
  while (rt_setup_state_.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const std::string rt_summary = rt_report_.Summary();
  spdlog::info("RT thread: {}", rt_summary);
  if (rt_setup_state_.load() < 0) {
    for (const auto& refusal : rt_report_.Refusals(rt_request_)) spdlog::critical("real-time setup: {}", refusal);
    spdlog::critical("refusing to run without the real-time setup (rt.allow_non_rt = false in {})", config_.path);
    pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    rt_thread.join();
    return 3;
  }
  for (const auto& refusal : rt_report_.Refusals(rt_request_)) spdlog::warn("real-time setup: {} (allowed by rt.allow_non_rt)", refusal);
  telemetry_->SetRtSummary(rt_summary);
  std::thread telemetry_thread([this] { telemetry_->Run(stop_, start_ns_); });
  std::thread command_thread([this] { listener_->Run(stop_); });
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);

  ServiceSupervisor supervisor(config_.rig.name, config_.safety.hang_ms, options_.duration_s);
  SupervisorHooks hooks{[this] { return ServiceStatus(); }, [this] { return service_->stop_requested(); }, [this] { service_->ReloadParameters(); }};
  const StopCause cause = supervisor.Run(rt_thread.native_handle(), core_.engine().calls(), core_.stats(), *event_log_, hooks);
  switch (cause) {
    case StopCause::kSignal:
      event_log_->Report(Severity::kInfo, "stop", core_.stats().cycle.load(), fmt::format("signal {} received: driving the rig to its safe output", TerminationSignal().load()));
      break;
    case StopCause::kStopCommand: event_log_->Report(Severity::kInfo, "stop", core_.stats().cycle.load(), "stop command: driving the rig to its safe output"); break;
    case StopCause::kDuration:
      event_log_->Report(Severity::kInfo, "stop", core_.stats().cycle.load(), fmt::format("duration {} s reached: driving the rig to its safe output", options_.duration_s));
      break;
  }
  stop_.store(true);
  rt_thread.join();
  telemetry_thread.join();
  command_thread.join();
  service_->DrainEvents();
  core_.engine().active()->Deactivate();
  event_log_->Report(Severity::kInfo, "stopped", core_.stats().cycle.load(), fmt::format("stopped after {} cycles ({} overruns)", core_.stats().cycle.load(), core_.stats().overruns.load()));
  return 0;
}

}  // namespace rotorlab::daemon
