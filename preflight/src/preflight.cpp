#include "rotorlab/preflight/preflight.hpp"

#include <pthread.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <thread>

#include "certificate.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/config/error.hpp"
#include "rotorlab/control/step_metrics.hpp"
#include "rotorlab/host/plugin_host.hpp"
#include "rotorlab/plants/deployment_plant.hpp"
#include "rotorlab/plants/linearize.hpp"
#include "rotorlab/plants/plant_factory.hpp"
#include "rotorlab/plugin_api.h"
#include "rotorlab/rt/crash_guard.hpp"
#include "rotorlab/rt/latency_histogram.hpp"
#include "simulator.hpp"

namespace rotorlab::preflight {
namespace {

// A closed-loop pole whose growth or decay rate |ln ρ| / T is below this [1/s] (a time constant
// beyond 200 s) is on the unit circle to the certificate's accuracy: the identification resolves
// no slower mode from its 3 s of impulse response, and modes no input moves (the quadrotor's x
// and y) sit there exactly.
constexpr double kMarginalRatePerS = 0.005;
// The most time the certificate's identification may take, at the measured update time [s].
constexpr double kCertificateBudgetS = 30.0;
// How long the identification's controllers run at the operating point before the impulse, so
// that their start-up offsets have decayed [s].
constexpr double kSettleS = 10.0;

int64_t NowNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string Text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

class Findings {
 public:
  explicit Findings(Report& r) : r_(r) {}
  // One failure per kind: the first occurrence, which is what a user fixes first.
  void Add(FailureKind kind, const std::string& detail) {
    if (seen_.insert(kind).second) r_.failures.push_back({kind, detail});
  }
  [[nodiscard]] bool Has(FailureKind kind) const { return seen_.count(kind) > 0; }

 private:
  Report& r_;
  std::set<FailureKind> seen_;
};

// The file: loaded as rotorlabd loads it (host::PluginLibrary: the copy, dlopen, the entry symbol,
// the ABI version, the table's size and entries — every refusal an `abi` failure with the host's
// reason), then its schema, which the host does not judge. nullptr if nothing more can be done.
std::shared_ptr<host::PluginLibrary> Inspect(const std::string& path, Report& report, Findings& findings) {
  if (!std::filesystem::is_regular_file(path)) {
    findings.Add(FailureKind::kAbi, "no such file: " + path);
    return nullptr;
  }
  const std::string private_dir = (std::filesystem::temp_directory_path() / ("rotorlab-preflight-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(private_dir);
  std::shared_ptr<host::PluginLibrary> library;
  try {
    library = std::make_shared<host::PluginLibrary>(path, private_dir, "check");
  } catch (const std::exception& e) {
    findings.Add(FailureKind::kAbi, e.what());
  }
  std::error_code ec;
  std::filesystem::remove_all(private_dir, ec);  // the copy is mapped (or was refused)
  if (!library) return nullptr;
  const rl_plugin& t = library->table();
  report.abi_version = t.abi_version;
  report.struct_size = t.struct_size;
  report.name = t.name;
  report.version = t.version;
  report.n_y = t.n_y;
  report.n_r = t.n_r;
  report.n_u = t.n_u;
  report.schema_entries = t.n_schema;
  std::set<std::string> keys;
  for (size_t i = 0; t.schema != nullptr && i < t.n_schema; ++i) {
    const rl_param_schema& s = t.schema[i];
    const std::string key = s.key != nullptr ? s.key : "";
    if (key.empty()) findings.Add(FailureKind::kSchema, "entry " + std::to_string(i) + " has no key");
    else if (!keys.insert(key).second) findings.Add(FailureKind::kSchema, "'" + key + "' is declared twice");
    if (s.kind == RL_PARAM_NUMBER && !(s.min <= s.default_number && s.default_number <= s.max)) {
      findings.Add(FailureKind::kSchema, "'" + key + "': default " + Text(s.default_number) + " outside its range [" + Text(s.min) + ", " + Text(s.max) + "]");
    }
    if (s.kind == RL_PARAM_STRING && s.choices != nullptr && s.default_text != nullptr) {
      const std::string choices = std::string("|") + s.choices + "|";
      if (choices.find("|" + std::string(s.default_text) + "|") == std::string::npos) {
        findings.Add(FailureKind::kSchema, "'" + key + "': default '" + s.default_text + "' is not one of " + s.choices);
      }
    }
    if (s.kind > RL_PARAM_NUMBERS) findings.Add(FailureKind::kSchema, "'" + key + "': unknown kind " + std::to_string(static_cast<int>(s.kind)));
  }
  return library;
}

// Runs calls to the plugin guarded against crashes, and a watchdog that interrupts a call that
// does not return within the hang limit.
class GuardedCaller {
 public:
  explicit GuardedCaller(double hang_ms) : hang_ns_(static_cast<int64_t>(hang_ms * 1e6)), caller_(pthread_self()) {
    rt::InstallCrashGuard();
    rt::PrepareGuardedThread();
    watchdog_ = std::thread([this] {
      while (!stop_.load(std::memory_order_acquire)) {
        const int64_t started = started_ns_.load(std::memory_order_acquire);
        if (started != 0 && NowNs() - started > hang_ns_) {
          rt::InterruptGuardedCall(caller_);
          started_ns_.store(0, std::memory_order_release);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
  }
  ~GuardedCaller() {
    stop_.store(true, std::memory_order_release);
    watchdog_.join();
  }
  GuardedCaller(const GuardedCaller&) = delete;
  GuardedCaller& operator=(const GuardedCaller&) = delete;

  template <typename F>
  rt::GuardOutcome Call(F&& f, int* signal) noexcept {
    started_ns_.store(NowNs(), std::memory_order_release);
    const rt::GuardOutcome outcome = rt::RunGuarded(std::forward<F>(f), signal);
    started_ns_.store(0, std::memory_order_release);
    return outcome;
  }

 private:
  int64_t hang_ns_;
  pthread_t caller_;
  std::atomic<int64_t> started_ns_{0};
  std::atomic<bool> stop_{false};
  std::thread watchdog_;
};

// Reports a guarded call that did not return; true if it did.
bool Returned(rt::GuardOutcome outcome, int signal, const std::string& what, double hang_ms, Findings& findings) {
  if (outcome == rt::GuardOutcome::kCrashed) {
    findings.Add(FailureKind::kCrash, what + " raised signal " + std::to_string(signal) + " (" + strsignal(signal) + ")");
    return false;
  }
  if (outcome == rt::GuardOutcome::kInterrupted) {
    findings.Add(FailureKind::kHang, what + " did not return within " + Text(hang_ms) + " ms");
    return false;
  }
  return true;
}

// "the output az = -2.3 rad left the envelope [-2.25, 2.25]", or nothing.
std::optional<std::string> OutsideEnvelope(const config::Deployment& d, const plants::Plant& plant, std::span<const double> y) {
  for (size_t i = 0; i < y.size(); ++i) {
    const auto [lo, hi] = config::EnvelopeOf(d.rig, i);
    if (!(y[i] >= lo && y[i] <= hi)) {
      return "the output " + std::string(plant.output_names()[i]) + " = " + Text(y[i]) + " " + std::string(plant.output_unit(i)) + " left the envelope [" + Text(lo) +
             ", " + Text(hi) + "]";
    }
  }
  return std::nullopt;
}

// The output the trim solver's coordinate is (TRMS and CE-150: "el", the quadrotor: "z").
int TrimOutput(const plants::Plant& plant) {
  const std::string_view want = plant.trim_coordinate() == "altitude" ? "z" : "el";
  for (size_t i = 0; i < plant.num_outputs(); ++i) {
    if (plant.output_names()[i] == want) return static_cast<int>(i);
  }
  return -1;
}

// --from: the simulation starts where the rig is, at rest at its last measured outputs, its
// actuators at the trim of that point (the rest state where there is none); `seed_u` takes the
// trim's command, which the candidate is activated with. @throws std::invalid_argument.
void PlaceAtOutputs(const std::vector<double>& y, const plants::Plant& plant, config::Deployment& d, std::vector<double>& seed_u) {
  if (y.size() != plant.num_outputs()) throw std::invalid_argument("--from needs " + std::to_string(plant.num_outputs()) + " values, one per output");
  for (double v : y) {
    if (!std::isfinite(v)) throw std::invalid_argument("--from: a non-finite output");
  }
  std::vector<double> x(plant.num_states()), u(plant.num_inputs());
  const int trim_out = TrimOutput(plant);
  if (trim_out >= 0 && plant.Trim(y[static_cast<size_t>(trim_out)], x, u)) {
    seed_u = u;
  } else {
    plant.RestState(x);
  }
  plant.PlaceAt(y, x);
  d.sim.initial_state = x;
}

// The step's reference: --reference, else the deployment's initial one if it is not all zero,
// else the rest outputs plus kDefaultStepOfSpan of each bounded output's envelope span, kept
// kStepMarginOfSpan inside it.
constexpr double kDefaultStepOfSpan = 0.10, kStepMarginOfSpan = 0.05;
std::vector<double> ChooseReference(const Options& o, const config::Deployment& d, const plants::Plant& plant, std::span<const double> y_rest) {
  if (!o.reference.empty()) return o.reference;
  const bool any = std::any_of(d.rig.reference.begin(), d.rig.reference.end(), [](double v) { return v != 0.0; });
  if (any) return d.rig.reference;
  std::vector<double> r(y_rest.begin(), y_rest.end());
  for (size_t i = 0; i < plant.num_outputs(); ++i) {
    const auto [lo, hi] = config::EnvelopeOf(d.rig, i);
    const double span = hi - lo;
    if (std::isfinite(span)) r[i] = std::clamp(y_rest[i] + kDefaultStepOfSpan * span, lo + kStepMarginOfSpan * span, hi - kStepMarginOfSpan * span);
  }
  return r;
}

// The controller's Markov parameters at the operating point (y = r = y_op): two fresh instances,
// settled for `settle` updates, then +ε and −ε on each output in turn; central differences.
std::optional<std::vector<Eigen::MatrixXd>> Markov(const std::shared_ptr<host::PluginLibrary>& library, const host::RigShape& shape,
                                                   const config::ControllerConfig& cc, std::span<const double> y_op, std::span<const double> u_op,
                                                   size_t length, GuardedCaller& caller, double hang_ms, Findings& findings, std::string& note) {
  const size_t ny = shape.n_y, nu = shape.n_u;
  const size_t settle = static_cast<size_t>(std::ceil(kSettleS / shape.period_s));
  std::vector<Eigen::MatrixXd> h(length, Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nu), static_cast<Eigen::Index>(ny)));
  for (size_t j = 0; j < ny; ++j) {
    double scale = 1.0;
    for (size_t i = 0; i < ny; ++i) scale = std::max(scale, std::abs(y_op[i]));
    const double eps = 1e-5 * scale;
    std::array<std::vector<std::array<double, RL_MAX_SIGNALS>>, 2> u_run;
    for (int sign = 0; sign < 2; ++sign) {
      std::unique_ptr<host::ControllerInstance> inst;
      try {
        inst = std::make_unique<host::ControllerInstance>(library, shape, cc);
      } catch (const std::exception& e) {
        note = std::string("a second instance would not configure: ") + e.what();
        return std::nullopt;
      }
      std::array<double, RL_MAX_SIGNALS> y{}, r{}, u{};
      std::copy(y_op.begin(), y_op.end(), y.begin());
      std::copy(y_op.begin(), y_op.end(), r.begin());
      std::copy(u_op.begin(), u_op.end(), u.begin());
      const rl_seed seed{y.data(), r.data(), u.data()};
      int signal = 0;
      rl_status st = RL_OK;
      if (!Returned(caller.Call([&] { st = inst->Activate(seed); }, &signal), signal, "activate", hang_ms, findings)) {
        inst->Quarantine();
        (void)inst.release();
        return std::nullopt;
      }
      for (size_t k = 0; k < settle + length; ++k) {
        std::array<double, RL_MAX_SIGNALS> y_k = y;
        if (k == settle) y_k[j] += sign == 0 ? eps : -eps;
        const rl_update_in in{k + 1, static_cast<double>(k) * shape.period_s, shape.period_s, shape.period_s, y_k.data(), r.data()};
        rl_update_out out{u.data()};
        if (!Returned(caller.Call([&] { st = inst->Update(in, out); }, &signal), signal, "update", hang_ms, findings)) {
          inst->Quarantine();
          (void)inst.release();
          return std::nullopt;
        }
        if (k >= settle) u_run[static_cast<size_t>(sign)].push_back(u);
      }
    }
    for (size_t k = 0; k < length; ++k) {
      for (size_t i = 0; i < nu; ++i) h[k](static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = (u_run[0][k][i] - u_run[1][k][i]) / (2.0 * eps);
    }
  }
  return h;
}

void WriteCsv(const std::string& path, const plants::Plant& plant, const std::vector<double>& t, const std::vector<std::vector<double>>& y,
              const std::vector<std::vector<double>>& r, const std::vector<std::vector<double>>& u, Findings& findings) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    findings.Add(FailureKind::kConfigure, "cannot write " + path);
    return;
  }
  std::fprintf(f, "t_s");
  for (auto n : plant.output_names()) std::fprintf(f, ",y_%.*s", static_cast<int>(n.size()), n.data());
  for (auto n : plant.output_names()) std::fprintf(f, ",r_%.*s", static_cast<int>(n.size()), n.data());
  for (auto n : plant.input_names()) std::fprintf(f, ",u_%.*s", static_cast<int>(n.size()), n.data());
  std::fprintf(f, "\n");
  for (size_t k = 0; k < t.size(); ++k) {
    std::fprintf(f, "%.6f", t[k]);
    for (const auto& v : y) std::fprintf(f, ",%.9g", v[k]);
    for (const auto& v : r) std::fprintf(f, ",%.9g", v[k]);
    for (const auto& v : u) std::fprintf(f, ",%.9g", v[k]);
    std::fprintf(f, "\n");
  }
  std::fclose(f);
}

}  // namespace

const char* KindName(FailureKind kind) noexcept {
  switch (kind) {
    case FailureKind::kAbi: return "abi";
    case FailureKind::kSchema: return "schema";
    case FailureKind::kConfigure: return "configure";
    case FailureKind::kActivate: return "activate";
    case FailureKind::kError: return "error";
    case FailureKind::kAllocation: return "allocation";
    case FailureKind::kLock: return "lock";
    case FailureKind::kTime: return "time";
    case FailureKind::kNonFinite: return "non_finite";
    case FailureKind::kLimits: return "limits";
    case FailureKind::kEnvelope: return "envelope";
    case FailureKind::kCrash: return "crash";
    case FailureKind::kHang: return "hang";
    case FailureKind::kUnstable: return "unstable";
  }
  return "";
}

Report Run(const Options& o, const GuardHooks& hooks) {
  Report report;
  Findings findings(report);
  report.guard_active = hooks.active;
  const std::shared_ptr<host::PluginLibrary> library = Inspect(o.library, report, findings);
  if (!library) return report;

  config::Deployment d;
  std::unique_ptr<plants::Plant> plant;
  std::optional<sim::Simulator> sim;
  std::vector<double> seed_u;  // the command the rig holds where it starts (--from); empty: the safe output
  try {
    d = config::LoadDeployment(o.deployment);
    plant = plants::MakeDeploymentPlant(d);
    plants::ResolveEnvelope(d, *plant);
    if (!o.from_outputs.empty()) PlaceAtOutputs(o.from_outputs, *plant, d, seed_u);
    // Lockstep as `rotorlab experiment` runs it: one sample per control period.
    d.sim.rate_hz = d.executive.rate_hz;
    d.sim.step_s = std::min(d.sim.step_s, 1.0 / d.sim.rate_hz);
    sim.emplace(d);
  } catch (const std::exception& e) {
    findings.Add(FailureKind::kConfigure, std::string("the deployment: ") + e.what());
    return report;
  }
  const host::RigShape shape = host::RigShapeOf(d, *plant);
  report.period_us = shape.period_s * 1e6;
  config::ControllerConfig cc;
  cc.name = report.name;
  cc.plugin = report.name;
  if (!o.controller.empty()) {
    const config::ControllerConfig* from = d.FindController(o.controller);
    if (from == nullptr) {
      findings.Add(FailureKind::kConfigure, "the deployment has no [controllers." + o.controller + "]");
      return report;
    }
    cc.params = from->params;
  }
  for (const Setting& p : o.params) {  // --params over the controller's
    auto same = std::find_if(cc.params.begin(), cc.params.end(), [&p](const Setting& q) { return q.key == p.key; });
    if (same != cc.params.end()) *same = p;
    else cc.params.push_back(p);
  }

  GuardedCaller caller(o.hang_ms);
  int signal = 0;
  std::unique_ptr<host::ControllerInstance> inst;
  std::string configure_error;
  const auto configured = caller.Call(
      [&] {
        try {
          inst = std::make_unique<host::ControllerInstance>(library, shape, cc);
        } catch (const std::exception& e) {
          configure_error = e.what();
        }
      },
      &signal);
  if (!Returned(configured, signal, "create/configure", o.hang_ms, findings)) return report;
  if (!inst) {
    findings.Add(FailureKind::kConfigure, configure_error);
    return report;
  }

  // The closed loop: the simulator (the deployment's plant, sensors and noise) in lockstep, one
  // sample per update, the command held over the period.
  const size_t ny = shape.n_y, nu = shape.n_u;
  std::array<double, RL_MAX_SIGNALS> y{}, r{}, u{}, y_true{};
  (void)sim->Sense(std::span<double>(y.data(), ny));
  plant->Output(sim->state(), std::span<double>(y_true.data(), ny));
  report.reference = ChooseReference(o, d, *plant, std::span<const double>(y_true.data(), ny));
  if (report.reference.size() != ny) {
    findings.Add(FailureKind::kConfigure, "--reference needs " + std::to_string(ny) + " values, one per output");
    return report;
  }
  if (auto why = config::OutsideEnvelope(d.rig, report.reference)) {
    findings.Add(FailureKind::kConfigure, *why);
    return report;
  }
  std::copy(report.reference.begin(), report.reference.end(), r.begin());
  plant->SafeInput(std::span<double>(u.data(), nu));
  if (seed_u.size() == nu) std::copy(seed_u.begin(), seed_u.end(), u.begin());
  const rl_seed seed{y.data(), r.data(), u.data()};
  rl_status st = RL_OK;
  if (!Returned(caller.Call([&] { st = inst->Activate(seed); }, &signal), signal, "activate", o.hang_ms, findings)) {
    inst->Quarantine();
    (void)inst.release();  // never touched again, never unloaded
    return report;
  }
  if (st != RL_OK) findings.Add(FailureKind::kActivate, "activate returned status " + std::to_string(static_cast<int>(st)));

  const auto updates = static_cast<uint64_t>(std::llround(o.seconds / shape.period_s));
  rt::LatencyHistogram update_times;  // the daemon's own timing statistics (within 6.25 %)
  std::vector<double> t_log;
  std::vector<std::vector<double>> y_log(ny), r_log(ny), u_log(nu);
  report.ran = true;
  bool crashed = false;
  for (uint64_t k = 0; k < updates; ++k) {
    const double t = static_cast<double>(k) * shape.period_s;
    const rl_update_in in{k + 1, t, shape.period_s, shape.period_s, y.data(), r.data()};
    rl_update_out out{u.data()};
    if (hooks.active) hooks.arm();
    const int64_t t0 = NowNs();
    const auto outcome = caller.Call([&] { st = inst->Update(in, out); }, &signal);
    const int64_t t1 = NowNs();
    if (hooks.active) {
      const GuardCounts c = hooks.disarm();
      report.counts.allocations += c.allocations;
      report.counts.frees += c.frees;
      report.counts.locks += c.locks;
    }
    if (!Returned(outcome, signal, "update at t = " + Text(t) + " s", o.hang_ms, findings)) {
      crashed = true;
      break;
    }
    ++report.updates;
    update_times.Record(t1 - t0);
    if (st != RL_OK) {
      findings.Add(FailureKind::kError, "update returned status " + std::to_string(static_cast<int>(st)) + " at t = " + Text(t) + " s");
      break;
    }
    bool finite = true;
    for (size_t i = 0; i < nu; ++i) {
      if (!std::isfinite(u[i])) {
        finite = false;
        findings.Add(FailureKind::kNonFinite, "u[" + std::to_string(i) + "] = " + Text(u[i]) + " at t = " + Text(t) + " s");
      } else if (u[i] < shape.u_min[i] - 1e-9 * std::abs(shape.u_min[i]) - 1e-12 || u[i] > shape.u_max[i] + 1e-9 * std::abs(shape.u_max[i]) + 1e-12) {
        findings.Add(FailureKind::kLimits, "u[" + std::to_string(i) + "] = " + Text(u[i]) + " outside [" + Text(shape.u_min[i]) + ", " + Text(shape.u_max[i]) +
                                               "] at t = " + Text(t) + " s");
      }
    }
    if (!finite) break;
    sim->ApplyCommand(std::span<const double>(u.data(), nu), static_cast<int64_t>(t * 1e9));
    sim->Advance();
    (void)sim->Sense(std::span<double>(y.data(), ny));
    plant->Output(sim->state(), std::span<double>(y_true.data(), ny));
    t_log.push_back(t + shape.period_s);
    for (size_t i = 0; i < ny; ++i) {
      y_log[i].push_back(y_true[i]);
      r_log[i].push_back(r[i]);
    }
    for (size_t i = 0; i < nu; ++i) u_log[i].push_back(u[i]);
    if (auto why = OutsideEnvelope(d, *plant, std::span<const double>(y_true.data(), ny))) {
      findings.Add(FailureKind::kEnvelope, "at t = " + Text(t + shape.period_s) + " s " + *why);
      break;
    }
  }
  if (crashed) {
    inst->Quarantine();
    (void)inst.release();
  }
  const rt::Percentiles times = update_times.Snapshot();
  report.update_p50_us = 1e-3 * static_cast<double>(times.p50_ns);
  report.update_p99_us = 1e-3 * static_cast<double>(times.p99_ns);
  report.update_max_us = 1e-3 * static_cast<double>(times.max_ns);
  if (report.update_p99_us > report.period_us) {
    findings.Add(FailureKind::kTime, "update p99 " + Text(report.update_p99_us) + " us is beyond the period " + Text(report.period_us) + " us");
  }
  if (hooks.active && report.counts.allocations + report.counts.frees > 0) {
    findings.Add(FailureKind::kAllocation, std::to_string(report.counts.allocations) + " allocations and " + std::to_string(report.counts.frees) + " frees in " +
                                               std::to_string(report.updates) + " updates");
  }
  if (hooks.active && report.counts.locks > 0) {
    findings.Add(FailureKind::kLock, std::to_string(report.counts.locks) + " lock calls (mutex, rwlock, semaphore, condition) in " + std::to_string(report.updates) + " updates");
  }
  if (t_log.size() >= 2) {
    for (size_t i = 0; i < ny; ++i) {
      if (std::abs(report.reference[i] - y_log[i].front()) < 1e-9) continue;  // no step on this output
      const control::StepMetrics m = control::ComputeStepMetrics(t_log, y_log[i], r_log[i]);
      report.step.push_back({std::string(plant->output_names()[i]), m.rise_s, m.settling_s, m.overshoot, m.sse, m.iae});
    }
  }
  if (!o.csv_path.empty()) WriteCsv(o.csv_path, *plant, t_log, y_log, r_log, u_log, findings);
  if (crashed || findings.Has(FailureKind::kHang)) return report;

  // The linear certificate at the reference's trim.
  const int trim_out = TrimOutput(*plant);
  std::vector<double> x_op(plant->num_states()), u_op(nu), y_op(ny);
  if (trim_out < 0 || !plant->Trim(report.reference[static_cast<size_t>(trim_out)], x_op, u_op)) {
    report.certificate_note = "no trim at the reference: not certified";
  } else {
    plant->PlaceAt(report.reference, x_op);  // the other measured coordinates where the reference has them
    plant->Output(x_op, y_op);
    try {
      control::StateSpace lin = plants::Linearize(*plant, Eigen::Map<const Eigen::VectorXd>(x_op.data(), static_cast<Eigen::Index>(x_op.size())),
                                                  Eigen::Map<const Eigen::VectorXd>(u_op.data(), static_cast<Eigen::Index>(nu)));
      const control::StateSpace discrete = control::C2dZoh(lin, shape.period_s);
      // Lags up to 3 s (Realize spaces them), at least a 60 × 60 block Hankel matrix.
      const size_t kMarkovLength = std::max<size_t>(122, 2 * static_cast<size_t>(std::llround(3.0 / shape.period_s)) + 4);
      // The identification runs 2 × n_y × (settle + length) updates: a controller too slow to do
      // that in kCertificateBudgetS (it already failed on time) is not certified.
      const double identify_s = 2.0 * static_cast<double>(ny) * (kSettleS / shape.period_s + static_cast<double>(kMarkovLength)) * report.update_p50_us * 1e-6;
      if (identify_s > kCertificateBudgetS) {
        report.certificate_note = "not certified: identifying the controller would take " + Text(identify_s) + " s of updates";
      } else if (auto h = Markov(library, shape, cc, y_op, u_op, kMarkovLength, caller, o.hang_ms, findings, report.certificate_note)) {
        std::vector<std::string> inputs;
        for (auto n : plant->input_names()) inputs.emplace_back(n);
        const Certificate c = Certify(discrete, *h, inputs);
        report.certified = true;
        report.spectral_radius = c.spectral_radius;
        report.controller_order = c.controller_order;
        report.margins = c.margins;
        report.certificate_note = "the controller identified from impulses at the trim (ERA, order " + std::to_string(c.controller_order) + "), the plant linearized there (ZOH)";
        // A pole on the unit circle (to the accuracy above) is marginal, said in the note, not a
        // failure. The linearization leaves Coulomb friction and saturation out (docs/models.md),
        // so a loop that only friction stabilizes is found unstable here: the message says so.
        const double rate_per_s = std::log(c.spectral_radius) / shape.period_s;
        if (rate_per_s > kMarginalRatePerS) {
          findings.Add(FailureKind::kUnstable, "the linear closed loop at the trim (the model without Coulomb friction or saturation) has spectral radius " +
                                                   Text(c.spectral_radius) + " (> 1): a mode growing at " + Text(rate_per_s) + " 1/s");
        } else if (rate_per_s > -kMarginalRatePerS) {
          report.certificate_note += "; marginal: a closed-loop pole on the unit circle to the certificate's accuracy (slower than 200 s, or a mode no input moves)";
        }
      }
    } catch (const std::exception& e) {
      report.certificate_note = std::string("not certified: ") + e.what();
    }
  }
  report.passed = report.failures.empty();
  return report;
}

}  // namespace rotorlab::preflight
