#include "rotorlab/engine/inproc_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <chrono>
#include <cmath>
#include <memory>
#include <span>
#include <stdexcept>

#include "rotorlab/daemon/loop_core.hpp"
#include "rotorlab/daemon/rt_messages.hpp"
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

// rotorlabd's side without its threads: the daemon's LoopCore, driven by the simulated run or the
// replay with their own sensor source and command sink, with what the daemon's other threads do
// done between cycles.
class LoopWiring {
 public:
  LoopWiring(const config::Deployment& deployment, const std::string& plugin_dir) : core_(deployment, plugin_dir) {}

  [[nodiscard]] const host::RigShape& rig() const noexcept { return core_.rig(); }

  // Between two cycles, what rotorlabd's other threads do: the records out (as State), the RT
  // events handled (retired controllers destroyed, faults and rollbacks said).
  void BetweenCycles(const RecordSink& sink, InprocOutcome& outcome) {
    daemon::TelemetryRecord rec;
    while (core_.ring().try_pop(rec)) {
      sink(rec, core_.names().Name(rec.controller_slot));
      ++outcome.cycles;
    }
    daemon::RtEvent e;
    while (core_.events().TryPop(e)) {
      switch (e.kind) {
        case daemon::RtEvent::Kind::kRetire: core_.store().Destroy(e.instance); break;
        case daemon::RtEvent::Kind::kReleaseBlock: e.instance->ReleaseParams(e.block); break;
        case daemon::RtEvent::Kind::kFault: outcome.log.push_back(fmt::format("cycle {}: fault {}", e.cycle, daemon::FaultName(e.fault.fault))); break;
        case daemon::RtEvent::Kind::kRolledBack:
          outcome.log.push_back(fmt::format("cycle {}: controller '{}' rolled back ({})", e.cycle, e.instance->name(), daemon::FaultName(e.reason)));
          break;
        case daemon::RtEvent::Kind::kScheduled:
          if (e.refused) outcome.log.push_back(fmt::format("cycle {}: a scheduled action was refused ({})", e.cycle, daemon::FaultName(e.reason)));
          break;
        default: break;
      }
    }
  }

  // The daemon's loop on these ends until `stop` (which the sensor source sets); returns the
  // loop's wall time [s].
  double Run(daemon::SensorSource& sensor, daemon::CommandSink& commands, std::atomic<bool>& stop) {
    daemon::LoopSettings settings = daemon::LoopSettingsOf(core_.deployment());
    settings.lossless_telemetry = false;  // drained before every cycle: the ring never fills
    const auto loop = core_.MakeLoop(settings, sensor, commands);
    try {
      rt::PrepareGuardedThread();  // as the daemon's RT thread: a controller's crash is caught, not fatal
    } catch (const std::exception&) {
    }
    const auto t_run = std::chrono::steady_clock::now();
    loop->Run(0, stop);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_run).count();
  }

 private:
  daemon::LoopCore core_;
};

// A recording's rows as the loop's samples, one per cycle, stamped with their time from the
// first row; the commands go nowhere (the records carry them).
class RecordedSensor final : public daemon::SensorSource, public daemon::CommandSink {
 public:
  RecordedSensor(const ReplayInput& in, std::atomic<bool>& stop, std::function<void()> between_cycles)
      : in_(in), stop_(stop), between_cycles_(std::move(between_cycles)) {}
  bool WaitForData(int64_t /*timeout_ns*/) noexcept override {
    between_cycles_();
    if (next_ < in_.t_s.size()) return true;
    stop_.store(true, std::memory_order_relaxed);
    return false;
  }
  bool TakeNewest(ipc::SensorSample& out) noexcept override {
    if (next_ >= in_.t_s.size()) return false;
    out = ipc::SensorSample{};
    out.seq = next_ + 1;
    out.t_sample_ns = std::llround((in_.t_s[next_] - in_.t_s.front()) * 1e9);
    out.n = static_cast<uint32_t>(in_.y.size());
    for (size_t i = 0; i < in_.y.size(); ++i) out.y[i] = in_.y[i][next_];
    ++next_;
    return true;
  }
  bool Publish(const ipc::ActuatorCommand& /*command*/) noexcept override { return true; }

 private:
  const ReplayInput& in_;
  std::atomic<bool>& stop_;
  std::function<void()> between_cycles_;
  size_t next_ = 0;
};

}  // namespace

InprocOutcome RunInproc(const config::Deployment& deployment, const InprocOptions& options, const RecordSink& sink) {
  if (deployment.executive.timing != config::Timing::kLockstep) {
    throw std::runtime_error("the in-process engine runs lockstep deployments (executive.timing = \"lockstep\"), not \"" +
                             std::string(config::TimingName(deployment.executive.timing)) + "\"");
  }
  if (!(options.duration_s > 0)) throw std::runtime_error("the in-process engine needs a duration > 0");
  InprocOutcome outcome;
  LoopWiring wiring(deployment, options.plugin_dir);
  const host::RigShape& rig = wiring.rig();

  // rotorlab-sim's side, from the deployment as it reads it.
  sim::Simulator simulator(deployment);
  PeriodLog period_log(simulator, static_cast<size_t>(std::llround(options.duration_s / simulator.period_s())) + 2);
  std::atomic<bool> stop{false};
  SteppedSimulator ends(simulator, period_log, rig.n_y, rig.n_u, options.duration_s, stop, [&] { wiring.BetweenCycles(sink, outcome); });
  outcome.run_s = wiring.Run(ends, ends, stop);
  wiring.BetweenCycles(sink, outcome);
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

InprocOutcome RunReplay(const config::Deployment& deployment, const std::string& controller, const ReplayInput& in, const RecordSink& sink) {
  config::Deployment d = deployment;
  if (d.FindController(controller) == nullptr) throw std::runtime_error("the deployment " + d.path + " has no controller '" + controller + "'");
  if (in.t_s.empty()) throw std::runtime_error("nothing to replay: no rows");
  // Lockstep on the recording's time: a cycle per row, nothing but its samples.
  d.executive.timing = config::Timing::kLockstep;
  d.sim.mode = config::SimMode::kLockstep;
  d.rig.controller = controller;
  d.schedule.clear();
  d.excitation.clear();  // the replayed controller's own output: a recorded excitation is in the recorded u only
  auto reference_at = [&](size_t k) {
    std::vector<double> r;
    for (const auto& channel : in.r) r.push_back(channel[k]);
    return r;
  };
  auto changed_at = [&](size_t k) {
    for (const auto& channel : in.r) {
      if (channel[k] != channel[k - 1]) return true;
    }
    return false;
  };
  if (!in.r.empty()) {
    d.rig.reference = reference_at(0);
    // Each change of the recorded reference applied at its row's cycle, without a ramp (the
    // recording shows the reference the loop had, ramps included).
    for (size_t k = 1; k < in.t_s.size(); ++k) {
      if (!changed_at(k)) continue;
      config::ScheduledAction a;
      a.kind = config::ScheduledAction::Kind::kReference;
      a.t_s = static_cast<double>(k) / d.executive.rate_hz;  // PrepareSchedule puts t_s at cycle round(t_s · rate) + 1 = k + 1
      a.reference = reference_at(k);
      a.ramp_s = 0.0;
      d.schedule.push_back(a);
    }
  }
  InprocOutcome outcome;
  LoopWiring wiring(d, "");
  std::atomic<bool> stop{false};
  RecordedSensor ends(in, stop, [&] { wiring.BetweenCycles(sink, outcome); });
  outcome.run_s = wiring.Run(ends, ends, stop);
  wiring.BetweenCycles(sink, outcome);
  outcome.samples_published = in.t_s.size();
  return outcome;
}

}  // namespace rotorlab::engine
