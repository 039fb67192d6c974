// `rotorlab experiment SCENARIO.toml --out DIR` (docs/experiments.md): the whole stack in lockstep
// — iox-roudi (reused if one runs), rotorlab-sim, rotorlabd and a DDS recorder in this process —
// on a deployment derived from the scenario, or with `--engine inproc` the same simulator and
// control loop in this process (engine/inproc_run.hpp); then data.csv (every cycle), metrics.json
// and plots.
#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "commands.hpp"
#include "mcap_recording.hpp"
#include "rotorlab/common/number_text.hpp"
#include "rotorlab/common/child_process.hpp"
#include "rotorlab/common/csv_table.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/config/scenario.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/engine/inproc_run.hpp"
#include "rotorlab/control/step_metrics.hpp"
#include "rotorlab/host/check.hpp"
#include "rotorlab/stack/stack.hpp"
#include "rotorlab/ipc/dds.hpp"
#include "rotorlab/plants/deployment_plant.hpp"
#include "rotorlab/protocol/verbs.hpp"

namespace rotorlab::tools {
namespace {

namespace fs = std::filesystem;

/// rotorlabd and rotorlab-sim live next to this program (build/bin, or /usr/bin when installed);
/// "" (PATH) if they do not.
std::string SiblingDir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::exists(self.parent_path() / "rotorlabd")) return self.parent_path().string();
  return "";
}

/// The number after "key": in a JSON line (the simulator's exit summary).
double JsonNumber(const std::string& text, const std::string& key, double fallback) {
  const auto pos = text.find("\"" + key + "\":");
  if (pos == std::string::npos) return fallback;
  return std::strtod(text.c_str() + pos + key.size() + 3, nullptr);
}

std::string Tail(const std::string& text, size_t lines) {
  size_t pos = text.size();
  for (size_t n = 0; n <= lines && pos > 0; ++n) pos = text.rfind('\n', pos - 1);
  return pos == std::string::npos ? text : text.substr(pos + 1);
}

class Progress {
 public:
  Progress(double duration_s, bool quiet) : duration_s_(duration_s), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}
  void Update(double t_s, double wall_s) {
    if (quiet_) return;
    const double f = std::clamp(t_s / duration_s_, 0.0, 1.0);
    const double speed = wall_s > 0 ? t_s / wall_s : 0.0;
    if (tty_) {
      constexpr int kWidth = 40;
      const int filled = static_cast<int>(f * kWidth);
      std::fprintf(stderr, "\r  [%s%s] %3.0f %%  %7.2f / %.2f s simulated  %5.1fx real time", std::string(static_cast<size_t>(filled), '#').c_str(),
                   std::string(static_cast<size_t>(kWidth - filled), '.').c_str(), 100 * f, t_s, duration_s_, speed);
    } else if (static_cast<int>(10 * f) > last_decile_) {
      last_decile_ = static_cast<int>(10 * f);
      std::fprintf(stderr, "  %3d %%  %.2f / %.2f s simulated  %.1fx real time\n", 10 * last_decile_, t_s, duration_s_, speed);
    }
  }
  void Done() const {
    if (!quiet_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  double duration_s_;
  bool quiet_, tty_;
  int last_decile_ = -1;
};

struct Record {
  std::vector<StateSample> samples;       // by cycle
  std::vector<double> true_states;        // the simulator's state of each period (StatesFromLog)
  std::vector<std::vector<double>> true_y;  // per sample: h(x) of the simulator's true state
  uint64_t lost = 0;                      // cycles the recorder missed
};

/// The simulator's true state of each period from its log (row k is simulated time k·period):
/// the plant's states per row, one after another. @throws on a bad log.
std::vector<double> StatesFromLog(const std::string& sim_log, const plants::Plant& plant) {
  const CsvTable log = ReadCsv(sim_log);
  std::vector<size_t> x_cols;
  for (auto n : plant.state_names()) x_cols.push_back(log.Column("x_" + std::string(n)));
  std::vector<double> states;
  states.reserve(log.rows.size() * x_cols.size());
  for (const auto& row : log.rows) {
    for (size_t c : x_cols) states.push_back(row[c]);
  }
  return states;
}

/// The noise-free outputs h(x) at each recorded cycle, from the simulator's true states (row k is
/// simulated time k·period, as is the sample a cycle used). @throws if they end too early.
void AddTrueOutputs(Record& rec, const std::vector<double>& states, const plants::Plant& plant, double period_s) {
  const size_t n_x = plant.state_names().size();
  std::vector<double> x(n_x), y(plant.num_outputs());
  rec.true_y.clear();
  for (const auto& s : rec.samples) {
    const auto k = static_cast<size_t>(std::llround(s.t / period_s));
    if ((k + 1) * n_x > states.size()) throw std::runtime_error("the simulator log ends before cycle " + std::to_string(s.cycle));
    std::copy_n(states.begin() + static_cast<std::ptrdiff_t>(k * n_x), n_x, x.begin());
    plant.Output(x, y);
    rec.true_y.push_back(y);
  }
}

/// data.csv: t_s, cycle, y_*, r_*, u_*, controller, y_true_* — one row per cycle.
void WriteData(const std::string& path, const Record& rec, const plants::Plant& plant) {
  std::ofstream out(path);
  out << "t_s,cycle";
  for (auto n : plant.output_names()) out << ",y_" << n;
  for (auto n : plant.output_names()) out << ",r_" << n;
  for (auto n : plant.input_names()) out << ",u_" << n;
  out << ",controller";
  for (auto n : plant.output_names()) out << ",y_true_" << n;
  out << "\n";
  for (size_t k = 0; k < rec.samples.size(); ++k) {
    const StateSample& s = rec.samples[k];
    out << ExactText(s.t) << ',' << s.cycle;
    for (double v : s.y) out << ',' << ExactText(v);
    for (double v : s.r) out << ',' << ExactText(v);
    for (double v : s.u) out << ',' << ExactText(v);
    out << ',' << s.controller;
    for (double v : rec.true_y[k]) out << ',' << ExactText(v);
    out << '\n';
  }
}

/// run.mcap: every row of data.csv as the State message a monitor gets (/<rig>/state) and its true
/// outputs (/<rig>/true_output), on the simulated time (log and publish time = t).
void WriteRunMcap(const std::string& path, const std::string& rig, const Record& rec, const plants::Plant& plant) {
  McapRecording out(path, mcap::Compression::kZstd);
  std::string outputs, inputs;
  for (auto n : plant.output_names()) outputs += (outputs.empty() ? "" : ",") + std::string(n);
  for (auto n : plant.input_names()) inputs += (inputs.empty() ? "" : ",") + std::string(n);
  out.SetLabels(rig, outputs, inputs);
  StateSample s;  // each row under the scenario's rig name (the run's own is rig-expPID)
  for (size_t k = 0; k < rec.samples.size(); ++k) {
    s = rec.samples[k];
    s.rig = rig;
    const auto t_ns = static_cast<uint64_t>(std::llround(std::max(0.0, s.t) * 1e9));
    out.Write(rig, RecordedKind::kState, t_ns, t_ns, ToJson(s));
    json::Writer w;
    w.BeginObject().Key("cycle").Unsigned(s.cycle).Key("t").Number(s.t).Key("y").Numbers(rec.true_y[k]).EndObject();
    out.Write(rig, RecordedKind::kTrueOutput, t_ns, t_ns, w.str());
  }
  out.Close();
}

/// The recorded run as columns, for the metrics.
struct Columns {
  std::vector<double> t;
  std::vector<std::vector<double>> y_true, r, u;  // [channel][sample]
};

Columns ToColumns(const Record& rec, const plants::Plant& plant) {
  Columns c;
  const size_t n = rec.samples.size();
  c.t.resize(n);
  c.y_true.assign(plant.num_outputs(), std::vector<double>(n));
  c.r.assign(plant.num_outputs(), std::vector<double>(n));
  c.u.assign(plant.num_inputs(), std::vector<double>(n));
  for (size_t k = 0; k < n; ++k) {
    const StateSample& s = rec.samples[k];
    c.t[k] = s.t;
    for (size_t i = 0; i < c.r.size(); ++i) {
      c.y_true[i][k] = rec.true_y[k][i];
      c.r[i][k] = s.r[i];
    }
    for (size_t j = 0; j < c.u.size(); ++j) c.u[j][k] = s.u[j];
  }
  return c;
}

/// How many samples "steady" means at the end of a window of `len`: the last second, or the last
/// tenth of a shorter window (at least one).
size_t SteadyTail(size_t len, double period_s) {
  return std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(std::lround(1.0 / period_s)), len / 10));
}

/// One axis over the samples [begin, end): the step metrics of ComputeStepMetrics on the true
/// output (with σ = 0.01 rad of measurement noise the measured output of a 0.5 rad step never
/// stays inside the 2 % band), sse as the mean error over the window's last second (or tenth),
/// effort ∫u² dt and peak |u| of the axis' input (plant.axis_input; all inputs if none).
void WriteAxis(json::Writer& w, const Columns& c, const plants::Plant& plant, size_t axis, size_t begin, size_t end, double period_s) {
  const size_t len = end - begin;
  auto window = [&](const std::vector<double>& v) { return std::span<const double>(v.data() + begin, len); };
  const control::StepMetrics m =
      len >= 2 ? control::ComputeStepMetrics(window(c.t), window(c.y_true[axis]), window(c.r[axis])) : control::StepMetrics{};
  const size_t tail = SteadyTail(len, period_s);
  double error_sum = 0.0;
  for (size_t k = end - tail; k < end; ++k) error_sum += c.r[axis][k] - c.y_true[axis][k];
  const int a = plant.axis_input(axis);
  double effort = 0.0, peak = 0.0;
  for (size_t j = 0; j < c.u.size(); ++j) {
    if (a >= 0 && static_cast<size_t>(a) != j) continue;
    effort += control::SquareIntegral(window(c.t), window(c.u[j]));
    for (double v : window(c.u[j])) peak = std::max(peak, std::abs(v));
  }
  w.BeginObject();
  w.Key("rise_s").Number(m.rise_s).Key("settling_s").Number(m.settling_s).Key("overshoot").Number(m.overshoot);
  w.Key("sse").Number(std::abs(error_sum / static_cast<double>(tail))).Key("iae").Number(m.iae).Key("ise").Number(m.ise);
  w.Key("effort").Number(effort).Key("peak_u").Number(peak);
  w.Key("input").String(a >= 0 ? std::string(plant.input_names()[static_cast<size_t>(a)]) : std::string("all"));
  w.EndObject();
}

/// metrics.json (docs/experiments.md): "axes" is the first step (the scenario's first [[reference]],
/// or the deployment's reference from t = 0) up to the next [[reference]]; "steps" has every
/// [[reference]] entry's window; "inputs" and "controllers" cover the whole run.
std::string Metrics(const config::Scenario& sc, const config::RigConfig& rig, const Record& rec, const plants::Plant& plant, double period_s,
                    double wall_s) {
  const Columns c = ToColumns(rec, plant);
  const size_t n = c.t.size(), n_y = plant.num_outputs();
  std::vector<double> step_times;
  for (const auto& r : sc.references) step_times.push_back(r.t_s);
  if (step_times.empty() || step_times.front() > 0.0) step_times.insert(step_times.begin(), 0.0);
  auto index_at = [&](double t_s) {
    return static_cast<size_t>(std::lower_bound(c.t.begin(), c.t.end(), t_s - 0.5 * period_s) - c.t.begin());
  };
  auto window_of = [&](size_t s) { return std::pair{index_at(step_times[s]), s + 1 < step_times.size() ? index_at(step_times[s + 1]) : n}; };

  json::Writer w;
  w.BeginObject().Key("scenario").String(sc.path).Key("title").String(sc.title);
  w.Key("cycles").Unsigned(n).Key("lost_samples").Unsigned(rec.lost).Key("duration_s").Number(n > 0 ? c.t.back() : 0.0);
  w.Key("wall_s").Number(wall_s);
  // The envelope in effect (the deployment's, or the plant's stops less a margin), so that a figure
  // about leaving it can name it instead of copying its bound; null for an unbounded side.
  w.Key("envelope").BeginObject();
  if (!rig.output_min.empty() || !rig.output_max.empty()) {
    for (size_t i = 0; i < n_y; ++i) {
      const auto [lo, hi] = config::EnvelopeOf(rig, i);
      w.Key(plant.output_names()[i]).BeginObject().Key("min");
      std::isinf(lo) ? w.Null() : w.Number(lo);
      w.Key("max");
      std::isinf(hi) ? w.Null() : w.Number(hi);
      w.EndObject();
    }
  }
  w.EndObject();
  w.Key("axes").BeginObject();
  if (n >= 2) {
    const auto [begin, end] = window_of(0);
    for (size_t i = 0; i < n_y; ++i) {
      w.Key(plant.output_names()[i]);
      WriteAxis(w, c, plant, i, begin, end, period_s);
    }
  }
  w.EndObject();
  w.Key("steps").BeginArray();
  for (size_t s = 0; s < step_times.size() && n >= 2; ++s) {
    const auto [begin, end] = window_of(s);
    if (end <= begin + 1) continue;
    w.BeginObject().Key("t_s").Number(step_times[s]).Key("until_s").Number(c.t[end - 1]);
    w.Key("reference").Numbers(std::vector<double>(rec.samples[end - 1].r));
    w.Key("axes").BeginObject();
    for (size_t i = 0; i < n_y; ++i) {
      w.Key(plant.output_names()[i]);
      WriteAxis(w, c, plant, i, begin, end, period_s);
    }
    w.EndObject().EndObject();
  }
  w.EndArray();
  // Each scheduled push: the largest |r − y| of every axis until the next push (at most 5 s).
  std::vector<double> push_times;
  for (const auto& d : sc.disturbances) push_times.push_back(d.t_s);
  std::sort(push_times.begin(), push_times.end());
  w.Key("disturbances").BeginArray();
  for (const auto& d : sc.disturbances) {
    const auto next = std::upper_bound(push_times.begin(), push_times.end(), d.t_s);
    const double until = std::min(d.t_s + 5.0, next == push_times.end() ? d.t_s + 5.0 : *next);
    const size_t begin = index_at(d.t_s), end = index_at(until);
    w.BeginObject().Key("t_s").Number(d.t_s).Key("channel").String(d.channel).Key("value").Number(d.value).Key("until_s").Number(until);
    w.Key("peak_error").BeginObject();
    for (size_t i = 0; i < n_y; ++i) {
      double peak = 0.0;
      for (size_t k = begin; k < end; ++k) peak = std::max(peak, std::abs(c.r[i][k] - c.y_true[i][k]));
      w.Key(plant.output_names()[i]).Number(peak);
    }
    w.EndObject().EndObject();
  }
  w.EndArray();
  // The steady part of the run: the second half of the last [[reference]] entry's window.
  const size_t steady_begin = n >= 2 ? index_at(step_times.back() + 0.5 * (c.t.back() - step_times.back())) : 0;
  w.Key("inputs").BeginObject();
  for (size_t j = 0; j < c.u.size() && n >= 2; ++j) {
    double peak = 0, final_sum = 0;
    for (double v : c.u[j]) peak = std::max(peak, std::abs(v));
    const size_t tail = SteadyTail(n, period_s);
    for (size_t k = n - tail; k < n; ++k) final_sum += c.u[j][k];
    w.Key(plant.input_names()[j]).BeginObject();
    w.Key("initial").Number(c.u[j].front()).Key("final").Number(final_sum / static_cast<double>(tail)).Key("peak").Number(peak);
    double variation = 0.0;  // Σ|Δu|: how busy the actuator is (noise through a derivative shows here)
    for (size_t k = 1; k < n; ++k) variation += std::abs(c.u[j][k] - c.u[j][k - 1]);
    w.Key("effort").Number(control::SquareIntegral(c.t, c.u[j])).Key("variation").Number(variation);
    // How calm the actuator is: over the whole run, and once steady.
    const double lo = plant.input_min(j), hi = plant.input_max(j);
    const control::ActuatorActivity whole = control::ComputeActuatorActivity(c.u[j], lo, hi);
    const control::ActuatorActivity steady =
        control::ComputeActuatorActivity(std::span<const double>(c.u[j]).subspan(std::min(steady_begin, n - 1)), lo, hi);
    w.Key("saturated_fraction").Number(whole.saturated_fraction).Key("steady_from_s").Number(c.t[std::min(steady_begin, n - 1)]);
    w.Key("steady_median_abs_du").Number(steady.median_abs_step).Key("steady_median_abs_du_pct").Number(100.0 * steady.median_abs_step / (hi - lo));
    w.Key("steady_saturated_fraction").Number(steady.saturated_fraction).EndObject();
  }
  w.EndObject();
  // When the active controller changed (scheduled swaps, rollbacks).
  w.Key("controllers").BeginArray();
  for (size_t k = 0; k < n; ++k) {
    if (k == 0 || rec.samples[k].controller != rec.samples[k - 1].controller) {
      w.BeginObject().Key("t_s").Number(c.t[k]).Key("cycle").Unsigned(rec.samples[k].cycle).Key("controller").String(rec.samples[k].controller).EndObject();
    }
  }
  w.EndArray().EndObject();
  return w.str() + "\n";
}

// The run on the whole stack: RouDi (reused if one runs), rotorlabd, rotorlab-sim and this
// process's DDS recorder. Fills rec (sorted by cycle, duplicates dropped), published (the
// simulator's samples) and wall_s; returns 0, or the exit code of a failed run (said on stderr).
// `stack` outlives the call: a RouDi this run started stops after the results are written.
int RecordOnStack(const config::Scenario& sc, const config::Deployment& d, const std::string& dir, const std::string& deployment_path,
                  const std::string& rig_name, const ExperimentOptions& options, std::optional<stack::Stack>& stack_slot, Record& rec,
                  uint64_t& published_out, double& wall_out) {
  const double period_s = 1.0 / d.executive.rate_hz;
  const auto expected_cycles = static_cast<uint64_t>(std::llround(sc.duration_s * d.executive.rate_hz));
  // The stack: a RouDi of its own if none runs (stopped last), the daemon, then the simulator.
  stack::Stack& stack = stack_slot.emplace(SiblingDir(), deployment_path, dir, "", ".log");  // daemon.log, sim.log: docs/experiments.md
  (void)stack.EnsureRoudi();

  // The recorder subscribes before the daemon exists, and the simulator starts only once the
  // daemon's State writer has matched it: no cycle goes unrecorded.
  ipc::DdsParticipant participant(d.dds.domain, d.dds.loopback);
  // Tagged with this run's rig: the daemon's lossless hold waits for this reader, not for another
  // experiment's recorder on the same domain (which would release it before ours has matched).
  ipc::DdsReader state_reader(participant, &rotorlab_msg_State_desc, ipc::kStateTopic, ipc::TopicQos::kStateLossless, 256,
                              ipc::QosExtras::UserData(protocol::RigEndpointTag(rig_name)));
  rec.samples.reserve(expected_cycles + 16);
  auto take = [&] {
    state_reader.TakeEach<rotorlab_msg_State>([&](const rotorlab_msg_State& s) {
      if (rig_name == s.rig) rec.samples.push_back(Decode(s));
    });
  };

  ChildProcess& daemon = stack.StartDaemon();
  const auto t_start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(); };
  bool matched = false;
  while (!matched && elapsed() < 15.0) {
    if (!daemon.running()) {
      std::fprintf(stderr, "rotorlab experiment: rotorlabd exited before the run:\n%s", Tail(daemon.Stderr(), 20).c_str());
      return 1;
    }
    dds_subscription_matched_status_t st{};
    matched = dds_get_subscription_matched_status(state_reader.handle(), &st) == DDS_RETCODE_OK && st.current_count > 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!matched) {
    (void)stack.StopDaemon();
    std::fprintf(stderr, "rotorlab experiment: rotorlabd's State did not reach the recorder within 15 s (DDS domain %d)\n", d.dds.domain);
    return 1;
  }

  char duration[32];
  std::snprintf(duration, sizeof duration, "%.9g", sc.duration_s);
  ChildProcess& sim = stack.StartSim({"--duration", duration, "--log", dir + "/sim.csv"});
  const auto t_sim = std::chrono::steady_clock::now();
  Progress progress(sc.duration_s, options.quiet);
  // Lockstep time stands still while either end waits for the other: a lost sample or command
  // would wait for ever. A minute without a cycle is a stall, said with what each end last said.
  constexpr double kStallS = 60.0;
  auto last_growth = std::chrono::steady_clock::now();
  size_t last_count = 0;
  bool stalled = false;
  while (sim.running()) {
    if (state_reader.WaitForData(0.05)) take();
    progress.Update(rec.samples.empty() ? 0.0 : rec.samples.back().t, std::chrono::duration<double>(std::chrono::steady_clock::now() - t_sim).count());
    if (!daemon.running()) break;
    const auto now = std::chrono::steady_clock::now();
    if (rec.samples.size() != last_count) {
      last_count = rec.samples.size();
      last_growth = now;
    } else if (std::chrono::duration<double>(now - last_growth).count() > kStallS) {
      stalled = true;
      break;
    }
  }
  if (stalled) {
    progress.Done();
    std::fprintf(stderr,
                 "rotorlab experiment: the run stalled: no cycle for %.0f s after %zu recorded (t = %.9g of %.9g s); iox-roudi %s; logs in %s\n"
                 "-- rotorlab-sim:\n%s-- rotorlabd:\n%s",
                 kStallS, rec.samples.size(), rec.samples.empty() ? 0.0 : rec.samples.back().t, sc.duration_s,
                 stack::ProcessRunning("iox-roudi") ? "running" : "not running", dir.c_str(), Tail(sim.Stderr(), 10).c_str(), Tail(daemon.Stderr(), 10).c_str());
    return 1;  // the stack stops the simulator and the daemon
  }
  const double wall_s = wall_out = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_sim).count();
  const int sim_rc = sim.WaitFor(10.0).value_or(-1);
  // The tail of the run is still in flight from the daemon's telemetry thread.
  const auto published = published_out = static_cast<uint64_t>(JsonNumber(sim.Stdout(), "samples", 0));
  for (auto idle = std::chrono::steady_clock::now(); std::chrono::steady_clock::now() - idle < std::chrono::seconds(2);) {
    const size_t before = rec.samples.size();
    if (state_reader.WaitForData(0.05)) take();
    if (rec.samples.size() != before) idle = std::chrono::steady_clock::now();
    if (rec.samples.size() >= published) break;
  }
  progress.Update(rec.samples.empty() ? 0.0 : rec.samples.back().t + period_s, wall_s);
  progress.Done();
  const bool daemon_alive = daemon.running();
  const int daemon_rc = stack.StopDaemon(10.0).value_or(-1);
  // A RouDi this run started stops with the stack, after the results are written: another
  // experiment on the host may be using it, and it waits for that one (Stack::EnsureRoudi).

  // A simulator stopped from outside (SIGTERM: its RouDi stopping, an operator) exits 0 early: the
  // run is short, not done.
  if (sim_rc == 0 && published < expected_cycles + 1) {
    std::fprintf(stderr, "rotorlab experiment: the run stopped early: the simulator published %llu of %llu samples (t = %.9g of %.9g s); logs in %s\n%s%s",
                 static_cast<unsigned long long>(published), static_cast<unsigned long long>(expected_cycles + 1),
                 JsonNumber(sim.Stdout(), "t", 0.0), sc.duration_s, dir.c_str(), Tail(sim.Stderr(), 10).c_str(), Tail(daemon.Stderr(), 10).c_str());
    return 1;
  }
  if (sim_rc != 0 || !daemon_alive || daemon_rc != 0) {
    std::fprintf(stderr, "rotorlab experiment: the run failed (rotorlab-sim exit %d, rotorlabd %s exit %d); logs in %s\n%s%s", sim_rc,
                 daemon_alive ? "stopped with" : "died before the end,", daemon_rc, dir.c_str(), Tail(sim.Stderr(), 10).c_str(),
                 Tail(daemon.Stderr(), 10).c_str());
    return 1;
  }
  std::sort(rec.samples.begin(), rec.samples.end(), [](const auto& a, const auto& b) { return a.cycle < b.cycle; });
  rec.samples.erase(std::unique(rec.samples.begin(), rec.samples.end(), [](const auto& a, const auto& b) { return a.cycle == b.cycle; }),
                    rec.samples.end());
  return 0;
}

// The same run in this process (engine/inproc_run.hpp): the records as the daemon's State would
// carry them, the simulator's log in DIR/sim.csv.
int RecordInproc(const config::Scenario& sc, const config::Deployment& d, const std::string& dir, const ExperimentOptions& options, Record& rec,
                 uint64_t& published_out, double& wall_out) {
  const auto expected_cycles = static_cast<uint64_t>(std::llround(sc.duration_s * d.executive.rate_hz));
  rec.samples.reserve(expected_cycles + 16);
  engine::InprocOptions o;
  o.sim_log_path = dir + "/sim.csv";
  o.duration_s = sc.duration_s;
  Progress progress(sc.duration_s, options.quiet);
  const auto t_start = std::chrono::steady_clock::now();
  uint64_t shown = 0;
  engine::InprocOutcome outcome = engine::RunInproc(d, o, [&](const daemon::TelemetryRecord& r, const char* controller) {
    StateSample s;  // its rig stays empty: every record is this run's (the stack's recorder filters by it)
    s.cycle = r.cycle;
    s.t = NsToSeconds(r.t_ns);  // as the telemetry thread fills State.t
    s.y.assign(r.y, r.y + r.n_y);
    s.r.assign(r.r, r.r + r.n_r);
    s.u.assign(r.u, r.u + r.n_u);
    s.controller = controller;
    rec.samples.push_back(std::move(s));
    if (++shown % 1000 == 0) progress.Update(rec.samples.back().t, std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
  });
  wall_out = outcome.run_s;  // the loop, as the stack's wall_s is its run (not the set-up, not the logs written after)
  published_out = outcome.samples_published;
  rec.true_states = std::move(outcome.states);  // tens of MB for a long run: not copied
  progress.Update(rec.samples.empty() ? 0.0 : rec.samples.back().t + 1.0 / d.executive.rate_hz, wall_out);
  progress.Done();
  {
    std::ofstream log(dir + "/engine.log");
    for (const auto& line : outcome.log) log << line << "\n";
  }
  return 0;
}

}  // namespace

int RunExperiment(const ExperimentOptions& options) {
  const config::Scenario sc = config::LoadScenario(options.scenario);
  const config::Deployment base = config::LoadDeployment(sc.config_path);
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) throw std::runtime_error("cannot create " + options.out_dir + ": " + ec.message());
  const std::string dir = fs::absolute(options.out_dir).string();

  // The derived deployment, written next to the results: it is exactly what ran. The rig name is
  // this run's own, so that an experiment never touches a live rig on the same RouDi or domain.
  const std::string rig_name = base.rig.name.substr(0, 30) + "-exp" + std::to_string(getpid());
  const auto base_plant = plants::MakeDeploymentPlant(base);
  const std::vector<std::string_view> outputs(base_plant->output_names().begin(), base_plant->output_names().end());
  const std::string deployment_path = dir + "/deployment.toml";
  std::ofstream(deployment_path) << config::ExperimentDeployment(sc, outputs, rig_name);
  const config::Deployment d = config::LoadDeployment(deployment_path);
  const auto plant = plants::MakeDeploymentPlant(d);
  // The truth the simulator will run ([sim.truth]), built here so that a bad one is refused before
  // the start; its outputs of the logged true state are data.csv's y_true_ (where the outputs
  // depend on parameters, as a thrust stand's lift does, the deployment's model would not do).
  const auto simulated_plant = plants::MakeSimulatedPlant(d);
  // The envelope in effect, as the daemon derives it (the plant's stops when the file sets none).
  config::Deployment resolved = d;
  plants::DefaultEnvelope(resolved, *plant);
  {
    // The scenario's references inside the rig's envelope, named by the scenario's own lines (the
    // daemon would refuse the derived deployment's schedule, but by its lines).
    for (const auto& ref : sc.references) {
      if (auto why = config::OutsideEnvelope(resolved.rig, ref.value)) throw config::ConfigError(sc.path, ref.line, "reference.value", *why);
    }
  }
  if (options.check) {
    // Configure every controller the scenario runs, as rotorlabd will: bad [controller.params]
    // are found here rather than in the daemon's log.
    std::vector<std::string> used{d.rig.controller};
    for (const auto& w : sc.swaps) used.push_back(w.controller);
    try {
      (void)host::CheckDeployment(d, used);
    } catch (const config::ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rotorlab experiment: %s\n", e.what());
      return 2;
    }
    std::printf("%s: ok (%zu controller%s configured; derived deployment in %s)\n", sc.path.c_str(), used.size(), used.size() == 1 ? "" : "s",
                deployment_path.c_str());
    return 0;
  }
  const double period_s = 1.0 / d.executive.rate_hz;
  if (!options.quiet) {
    std::fprintf(stderr, "experiment '%s': %s, controller '%s', %.1f s at %.0f Hz, seed %llu -> %s\n", sc.title.c_str(), sc.config_path.c_str(),
                 d.rig.controller.c_str(), sc.duration_s, d.executive.rate_hz, static_cast<unsigned long long>(sc.seed), dir.c_str());
  }

  std::optional<stack::Stack> stack;  // the full stack's processes; destroyed last (see RecordOnStack)
  Record rec;
  uint64_t published = 0;
  double wall_s = 0.0;
  const int failed = options.engine == Engine::kInproc ? RecordInproc(sc, d, dir, options, rec, published, wall_s)
                                                       : RecordOnStack(sc, d, dir, deployment_path, rig_name, options, stack, rec, published, wall_s);
  if (failed != 0) return failed;
  rec.lost = published > rec.samples.size() ? published - rec.samples.size() : 0;

  if (rec.true_states.empty()) rec.true_states = StatesFromLog(dir + "/sim.csv", *simulated_plant);
  AddTrueOutputs(rec, rec.true_states, *simulated_plant, period_s);
  WriteData(dir + "/data.csv", rec, *plant);
  if (options.mcap) WriteRunMcap(dir + "/run.mcap", base.rig.name, rec, *plant);
  std::ofstream(dir + "/metrics.json") << Metrics(sc, resolved.rig, rec, *plant, period_s, wall_s);
  std::vector<std::pair<double, std::string>> changes;
  for (size_t k = 1; k < rec.samples.size(); ++k) {
    if (rec.samples[k].controller != rec.samples[k - 1].controller) changes.emplace_back(rec.samples[k].t, rec.samples[k].controller);
  }
  const bool plotted = options.plots && WritePlots(dir + "/data.csv", dir, sc.title, changes);
  if (!options.quiet) {
    std::fprintf(stderr, "%zu cycles in %.2f s (%.1fx real time)%s; wrote %s/data.csv, %smetrics.json%s\n", rec.samples.size(), wall_s,
                 sc.duration_s / wall_s, rec.lost > 0 ? "" : ", none lost", dir.c_str(), options.mcap ? "run.mcap, " : "", plotted ? ", outputs.png, inputs.png" : "");
  }
  if (rec.lost > 0) {
    std::fprintf(stderr, "rotorlab experiment: the recorder missed %llu of %llu cycles (data.csv has gaps; metrics.json says lost_samples)\n",
                 static_cast<unsigned long long>(rec.lost), static_cast<unsigned long long>(published));
    return 1;
  }
  return 0;
}

}  // namespace rotorlab::tools
