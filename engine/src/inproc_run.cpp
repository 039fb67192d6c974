#include "rotorlab/engine/inproc_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <span>
#include <stdexcept>

#include "rotorlab/daemon/control_loop.hpp"
#include "rotorlab/daemon/controller_names.hpp"
#include "rotorlab/daemon/controller_store.hpp"
#include "rotorlab/daemon/excitation_schedule.hpp"
#include "rotorlab/daemon/executive.hpp"
#include "rotorlab/daemon/request_port.hpp"
#include "rotorlab/daemon/rt_messages.hpp"
#include "rotorlab/daemon/safety_supervisor.hpp"
#include "rotorlab/daemon/swap_engine.hpp"
#include "rotorlab/host/plugin_host.hpp"
#include "rotorlab/plants/deployment_plant.hpp"
#include "rotorlab/rt/crash_guard.hpp"
#include "sim_log.hpp"
#include "simulator.hpp"

namespace rotorlab::engine {
namespace {

// Both ends of the loop's iceoryx services, with the simulator between them: rotorlab-sim's
// lockstep (drivers/sim/main.cpp RunLockstep) turned inside out, so that the loop's wait for a
// sample is where the simulator takes the loop's last command and advances one period.
// What rotorlab-sim --log writes of each period, kept in memory during the run (formatting it
// there would cost more than the run) and written afterwards.
class PeriodLog {
 public:
  /// `rows`: how many periods to make room for (the run's, so that nothing moves while it runs).
  PeriodLog(const sim::Simulator& sim, size_t rows)
      : n_y_(sim.plant().num_outputs()), n_u_(sim.plant().num_inputs()), n_d_(sim.disturbance().size()), n_x_(sim.state().size()) {
    values_.reserve(rows * width());
  }
  void Add(const sim::Simulator& sim, uint64_t seq, bool lost, std::span<const double> y) {
    values_.push_back(sim.time_s());
    values_.push_back(static_cast<double>(seq));
    values_.push_back(lost ? 1.0 : 0.0);
    values_.insert(values_.end(), y.begin(), y.end());
    values_.insert(values_.end(), sim.applied_input().begin(), sim.applied_input().end());
    values_.insert(values_.end(), sim.disturbance().begin(), sim.disturbance().end());
    values_.insert(values_.end(), sim.state().begin(), sim.state().end());
  }
  [[nodiscard]] size_t rows() const noexcept { return values_.size() / width(); }
  void Write(sim::SimLog& log) const {
    for (size_t k = 0; k < rows(); ++k) {
      const double* row = values_.data() + k * width();
      log.Row(row[0], static_cast<uint64_t>(row[1]), row[2] != 0.0, {row + 3, n_y_}, {row + 3 + n_y_, n_u_}, {row + 3 + n_y_ + n_u_, n_d_},
              {row + 3 + n_y_ + n_u_ + n_d_, n_x_});
    }
  }
  void CopyStates(std::vector<double>& out) const {
    out.clear();
    out.reserve(rows() * n_x_);
    for (size_t k = 0; k < rows(); ++k) {
      const double* x = values_.data() + k * width() + 3 + n_y_ + n_u_ + n_d_;
      out.insert(out.end(), x, x + n_x_);
    }
  }

 private:
  [[nodiscard]] size_t width() const noexcept { return 3 + n_y_ + n_u_ + n_d_ + n_x_; }
  size_t n_y_, n_u_, n_d_, n_x_;
  std::vector<double> values_;
};

class SteppedSimulator final : public daemon::SensorSource, public daemon::CommandSink {
 public:
  SteppedSimulator(sim::Simulator& sim, PeriodLog& log, uint32_t n_y, uint32_t n_u, double duration_s, std::atomic<bool>& stop,
                   std::function<void()> between_cycles)
      : sim_(sim), log_(log), n_y_(n_y), n_u_(n_u), duration_s_(duration_s), period_ns_(std::llround(1e9 * sim.period_s())), stop_(stop),
        between_cycles_(std::move(between_cycles)) {
    PublishNext();
  }

  bool WaitForData(int64_t /*timeout_ns*/) noexcept override {
    between_cycles_();
    if (has_pending_) return true;
    while (!Done()) {
      if (published_) {
        // The loop answers every fresh sample in the cycle that takes it.
        if (command_.seq == accepted_command_seq_ || command_.for_sample_seq != seq_ || command_.n != n_u_) {
          unanswered_ = true;
          break;
        }
        accepted_command_seq_ = command_.seq;
        sim_.ApplyCommand(std::span<const double>(command_.u, command_.n), 0);  // lockstep checks no command timeout
      }
      // A lost sample gets no answer: the held command stays for one more period.
      sim_.Advance();
      PublishNext();
      if (published_) return true;
    }
    stop_.store(true, std::memory_order_relaxed);
    return false;
  }
  bool TakeNewest(ipc::SensorSample& out) noexcept override {
    if (!has_pending_) return false;
    out = pending_;
    has_pending_ = false;
    return true;
  }
  bool Publish(const ipc::ActuatorCommand& command) noexcept override {
    command_ = command;
    return true;
  }

  [[nodiscard]] uint64_t samples() const noexcept { return samples_; }
  [[nodiscard]] bool unanswered() const noexcept { return unanswered_; }

 private:
  [[nodiscard]] bool Done() const noexcept { return duration_s_ > 0 && sim_.time_s() >= duration_s_ - 1e-12; }
  // Sample k, stamped with its simulated time (k − 1) periods, logged whether or not it is lost.
  void PublishNext() noexcept {
    ipc::SensorSample sample;
    sample.seq = seq_ + 1;
    sample.n = n_y_;
    sample.t_sample_ns = static_cast<int64_t>(sample.seq - 1) * period_ns_;
    const sim::Reading reading = sim_.Sense(std::span<double>(sample.y, sample.n));
    log_.Add(sim_, sample.seq, reading.lost, std::span<const double>(sample.y, sample.n));
    seq_ = sample.seq;
    published_ = !reading.lost;
    if (published_) {
      pending_ = sample;
      has_pending_ = true;
      ++samples_;
    }
  }

  sim::Simulator& sim_;
  PeriodLog& log_;
  uint32_t n_y_, n_u_;
  double duration_s_;
  int64_t period_ns_;
  std::atomic<bool>& stop_;
  std::function<void()> between_cycles_;
  ipc::SensorSample pending_{};
  bool has_pending_ = false;
  bool published_ = false;
  uint64_t seq_ = 0;
  uint64_t samples_ = 0;
  ipc::ActuatorCommand command_{};
  uint64_t accepted_command_seq_ = 0;
  bool unanswered_ = false;
};

}  // namespace

InprocOutcome RunInproc(const config::Deployment& deployment, const InprocOptions& options, const RecordSink& sink) {
  if (deployment.executive.timing != config::Timing::kLockstep) {
    throw std::runtime_error("the in-process engine runs lockstep deployments (executive.timing = \"lockstep\"), not \"" +
                             std::string(config::TimingName(deployment.executive.timing)) + "\"");
  }
  if (!(options.duration_s > 0)) throw std::runtime_error("the in-process engine needs a duration > 0");
  InprocOutcome outcome;

  // rotorlabd's side, as the Executive wires it (daemon/src/executive.cpp), without its threads.
  config::Deployment d = deployment;
  const std::unique_ptr<plants::Plant> plant = plants::MakeDeploymentPlant(d);
  plants::ResolveEnvelope(d, *plant);
  const host::RigShape rig = host::RigShapeOf(d, *plant);
  double safe_u[ipc::kMaxChannels] = {};
  double reference[ipc::kMaxChannels] = {};
  plant->SafeInput(std::span<double>(safe_u, rig.n_u));
  std::copy(d.rig.reference.begin(), d.rig.reference.end(), reference);
  daemon::SafetySupervisor supervisor(daemon::SafetyLimitsOf(d, rig.n_y));
  daemon::LoopStats stats;
  daemon::LoopTiming timing;
  auto ring = std::make_unique<daemon::TelemetryRing>();
  daemon::RtMailbox mailbox;
  daemon::RtEventQueue events;
  daemon::ControllerNames names;
  daemon::ControllerStore store(d, rig, host::PluginSearchPath(d, options.plugin_dir));
  host::ControllerInstance* initial = store.Create(*d.FindController(d.rig.controller));
  const uint32_t initial_slot = names.Assign(d.rig.controller);
  daemon::RequestPort requests(mailbox, events, daemon::PrepareSchedule(d, store, names));
  daemon::ExcitationSchedule excitation(d.excitation, plant->input_names(), d.executive.rate_hz);
  daemon::SwapEngine engine(rig, daemon::SwapLimitsOf(d), supervisor, requests, events, names, stats, timing, safe_u, initial, initial_slot);

  // rotorlab-sim's side, from the deployment as it reads it.
  sim::Simulator simulator(deployment);
  PeriodLog period_log(simulator, static_cast<size_t>(std::llround(options.duration_s / simulator.period_s())) + 2);

  // Between two cycles, what rotorlabd's other threads do: the records out (as State), the RT
  // events handled (retired controllers destroyed, faults and rollbacks said).
  auto between_cycles = [&] {
    daemon::TelemetryRecord rec;
    while (ring->try_pop(rec)) {
      sink(rec, names.Name(rec.controller_slot));
      ++outcome.cycles;
    }
    daemon::RtEvent e;
    while (events.TryPop(e)) {
      switch (e.kind) {
        case daemon::RtEvent::Kind::kRetire: store.Destroy(e.instance); break;
        case daemon::RtEvent::Kind::kReleaseBlock: e.instance->ReleaseParams(e.block); break;
        case daemon::RtEvent::Kind::kFault:
          outcome.log.push_back(fmt::format("cycle {}: fault {}", e.cycle, daemon::FaultName(e.fault.fault)));
          break;
        case daemon::RtEvent::Kind::kRolledBack:
          outcome.log.push_back(fmt::format("cycle {}: controller '{}' rolled back ({})", e.cycle, e.instance->name(), daemon::FaultName(e.reason)));
          break;
        case daemon::RtEvent::Kind::kScheduled:
          if (e.refused) outcome.log.push_back(fmt::format("cycle {}: a scheduled action was refused ({})", e.cycle, daemon::FaultName(e.reason)));
          break;
        default: break;
      }
    }
  };
  std::atomic<bool> stop{false};
  SteppedSimulator ends(simulator, period_log, rig.n_y, rig.n_u, options.duration_s, stop, between_cycles);
  daemon::LoopSettings settings = daemon::LoopSettingsOf(d);
  settings.lossless_telemetry = false;  // drained before every cycle: the ring never fills
  daemon::ControlLoop loop(rig, settings, ends, ends, supervisor, engine, requests, excitation, events, daemon::LoopOutputs{*ring, stats, timing},
                           safe_u, reference);
  try {
    rt::PrepareGuardedThread();  // as the daemon's RT thread: a controller's crash is caught, not fatal
  } catch (const std::exception&) {
  }
  const auto t_run = std::chrono::steady_clock::now();
  loop.Run(0, stop);
  between_cycles();
  outcome.run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_run).count();
  if (ends.unanswered()) throw std::runtime_error("the in-process loop did not answer sample " + std::to_string(ends.samples()));
  outcome.samples_published = ends.samples();
  outcome.state_size = simulator.state().size();
  period_log.CopyStates(outcome.states);
  if (!options.sim_log_path.empty()) {
    sim::SimLog log(options.sim_log_path, simulator.plant());
    period_log.Write(log);
  }
  return outcome;
}

}  // namespace rotorlab::engine
