// `rotorlab campaign SPEC --out DIR [--workers N] [--engine inproc|stack]` (docs/campaigns.md):
// the spec's runs (config/campaign.hpp), each `rotorlab experiment` on its own drawn scenario in
// DIR/runs/NNNNN, N at a time; then DIR/runs.csv (a row per run), DIR/summary.json (percentiles
// per axis and metric, the failures counted) and box plots and scatter plots of the metrics.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "rotorlab/common/number_text.hpp"
#include "rotorlab/common/child_process.hpp"
#include "rotorlab/common/csv_table.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/config/campaign.hpp"
#include "rotorlab/config/deployment.hpp"

namespace rotorlab::tools {
namespace {

namespace fs = std::filesystem;

// The metrics of metrics.json's `axes` that a campaign keeps (docs/experiments.md defines them).
const std::vector<std::string> kMetrics{"rise_s", "settling_s", "overshoot", "sse", "iae", "ise", "effort", "peak_u"};

struct RunResult {
  uint64_t index = 0;
  config::RunDraw draw;
  int exit_code = -1;
  bool has_metrics = false;
  std::string failure;                                     // empty: the run passed
  std::map<std::string, std::map<std::string, double>> axes;  // axis -> metric -> value
};

std::string RunDir(const std::string& out, uint64_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "runs/%05llu", static_cast<unsigned long long>(index));
  return out + "/" + name;
}

std::string SelfPath() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("rotorlab") : self.string();
}

// Whether a run failed the campaign's criteria, and why (docs/campaigns.md): it did not run, a
// fault latched (leaving the envelope among them), or an axis did not settle in its first step.
std::string Judge(const std::string& dir, const nlohmann::json& m, double period_s) {
  // A latched fault first: it is the cause of what follows (the safe output does not settle).
  for (const char* log : {"/engine.log", "/daemon.log"}) {
    std::ifstream in(dir + log);
    for (std::string line; std::getline(in, line);) {
      if (line.find(": fault ") != std::string::npos || line.find("safe output until `rotorlab reset`") != std::string::npos) return "a fault latched: " + line;
    }
  }
  const auto& steps = m.at("steps");
  const double window_s = steps.empty() ? m.value("duration_s", 0.0) : steps[0].value("until_s", 0.0) - steps[0].value("t_s", 0.0);
  // The first row is all the settling check needs of data.csv (a long run's file is large).
  CsvTable data;
  {
    std::ifstream in(dir + "/data.csv");
    std::string header, first;
    std::getline(in, header);
    std::getline(in, first);
    data = ParseCsv(header + "\n" + first + "\n", {});
  }
  for (const auto& [axis, values] : m.at("axes").items()) {
    // An axis held where it is (a step of 0: the quadrotor's x, y and angles) has no band to settle in.
    const auto has = [&](const std::string& name) { return std::find(data.columns.begin(), data.columns.end(), name) != data.columns.end(); };
    const std::string y_name = has("y_true_" + axis) ? "y_true_" + axis : "y_" + axis;
    if (data.rows.empty() || !has("r_" + axis) || !has(y_name)) continue;
    const double step = data.rows[0][data.Column("r_" + axis)] - data.rows[0][data.Column(y_name)];
    if (std::abs(step) < 1e-9) continue;
    const double settling = values.value("settling_s", 0.0);
    if (settling >= window_s - 1.5 * period_s) return axis + " did not settle";
  }
  // Leaving the envelope needs no check of its own: the supervisor judges every measured output
  // against the same envelope (metrics.json's) and latches an envelope fault, found above.
  return "";
}

RunResult Collect(uint64_t index, const config::RunDraw& draw, const std::string& dir, int exit_code, double period_s) {
  RunResult r;
  r.index = index;
  r.draw = draw;
  r.exit_code = exit_code;
  std::ifstream in(dir + "/metrics.json");
  if (exit_code != 0 || !in) {
    // The run log's last line says why.
    std::ifstream log(dir + "/run.log");
    std::string line, last;
    while (std::getline(log, line)) {
      if (!line.empty()) last = line;
    }
    r.failure = "did not run (exit " + std::to_string(exit_code) + "): " + last;
    return r;
  }
  try {
    const nlohmann::json m = nlohmann::json::parse(in);
    for (const auto& [axis, values] : m.at("axes").items()) {
      for (const auto& metric : kMetrics) {
        if (values.contains(metric) && values[metric].is_number()) r.axes[axis][metric] = values[metric].get<double>();
      }
    }
    r.has_metrics = true;
    r.failure = Judge(dir, m, period_s);
  } catch (const std::exception& e) {
    r.failure = std::string("unreadable results: ") + e.what();
    r.has_metrics = false;
  }
  return r;
}

// p-quantile by linear interpolation between order statistics (numpy's default).
double Quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}

class CampaignProgress {
 public:
  CampaignProgress(uint64_t total, bool quiet) : total_(total), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}
  void Update(uint64_t done, uint64_t failed) {
    if (quiet_) return;
    const uint64_t tenth = done * 10 / std::max<uint64_t>(total_, 1);
    if (!tty_ && tenth == last_tenth_ && done != total_) return;
    last_tenth_ = tenth;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done / std::max<uint64_t>(total_, 1));
    std::fprintf(stderr, "%s[%.*s%*s] %llu/%llu runs, %llu failed, %.1f runs/s, ETA %d:%02d%s", tty_ ? "\r" : "", filled, "==============================",
                 kWidth - filled, "", static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_), static_cast<unsigned long long>(failed), rate,
                 static_cast<int>(eta) / 60, static_cast<int>(eta) % 60, tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  void Done() {
    if (!quiet_ && tty_) std::fputc('\n', stderr);
  }

 private:
  uint64_t total_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_;
  uint64_t last_tenth_ = UINT64_MAX;
};

void WriteRunsCsv(const std::string& path, const config::CampaignSpec& spec, const std::vector<RunResult>& results, const std::vector<std::string>& axes) {
  std::ofstream out(path);
  out << "index,seed";
  for (const auto& v : spec.vary) out << "," << v.name;
  for (const auto& v : spec.grid) out << "," << v.name;
  out << ",failed,reason";
  for (const auto& a : axes) {
    for (const auto& m : kMetrics) out << "," << a << "." << m;
  }
  out << "\n";
  for (const auto& r : results) {
    out << r.index << "," << r.draw.seed;
    for (double f : r.draw.factors) out << "," << ExactText(f);
    out << "," << (r.failure.empty() ? 0 : 1) << "," << CsvField(r.failure);
    for (const auto& a : axes) {
      for (const auto& m : kMetrics) {
        const auto axis = r.axes.find(a);
        const bool has = axis != r.axes.end() && axis->second.count(m) > 0;
        out << "," << (has ? ExactText(axis->second.at(m)) : std::string("nan"));
      }
    }
    out << "\n";
  }
}

std::string Summary(const std::vector<RunResult>& results, const std::vector<std::string>& axes, uint64_t failed, uint64_t not_run) {
  json::Writer w;
  w.BeginObject().Key("runs").Unsigned(results.size()).Key("failed").Unsigned(failed).Key("not_run").Unsigned(not_run).Key("metrics").BeginObject();
  for (const auto& a : axes) {
    w.Key(a).BeginObject();
    for (const auto& m : kMetrics) {
      std::vector<double> v;
      for (const auto& r : results) {
        const auto axis = r.axes.find(a);
        if (axis != r.axes.end() && axis->second.count(m) > 0) v.push_back(axis->second.at(m));
      }
      if (v.empty()) continue;
      double mean = 0;
      for (double x : v) mean += x;
      mean /= static_cast<double>(v.size());
      double ss = 0;
      for (double x : v) ss += (x - mean) * (x - mean);
      const double sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
      w.Key(m).BeginObject().Key("p5").Number(Quantile(v, 0.05)).Key("p50").Number(Quantile(v, 0.5)).Key("p95").Number(Quantile(v, 0.95));
      w.Key("mean").Number(mean).Key("sd").Number(sd).EndObject();
    }
    w.EndObject();
  }
  w.EndObject().EndObject();
  return w.str() + "\n";
}

// Box plots of each axis' IAE, overshoot, settling time and peak input (boxplots.png), and the IAE
// of each axis against each varied factor, failed runs in red (vary_NAME.png). From runs.csv.
bool WriteCampaignPlots(const std::string& dir, const config::CampaignSpec& spec, const std::vector<std::string>& axes) {
  const std::vector<std::string> shown{"iae", "overshoot", "settling_s", "peak_u"};
  const size_t first_metric_col = 2 + spec.vary.size() + spec.grid.size() + 3;  // 1-based: index, seed, factors, failed, reason
  const size_t failed_col = 2 + spec.vary.size() + spec.grid.size() + 1;
  auto col = [&](size_t axis, const std::string& metric) {
    const size_t m = static_cast<size_t>(std::find(kMetrics.begin(), kMetrics.end(), metric) - kMetrics.begin());
    return first_metric_col + axis * kMetrics.size() + m;
  };
  const std::string csv = GnuplotQuoted(dir + "/runs.csv");
  std::ostringstream gp;
  gp << "# gnuplot " << dir << "/plot.gp  (written by rotorlab campaign)\nset datafile separator ','\nset datafile missing 'nan'\nset grid\n"
     << "set terminal pngcairo size " << 260 * shown.size() << "," << 60 + 260 * axes.size() << " font 'sans,9' noenhanced\n"
     << "set output '" << GnuplotQuoted(dir) << "/boxplots.png'\n"
     << "set style data boxplot\nset style boxplot outliers pointtype 7\nset pointsize 0.4\nunset key\nset xtics ('' 1)\n"
     << "set multiplot layout " << axes.size() << "," << shown.size() << " title '" << GnuplotQuoted(fs::path(spec.path).filename().string()) << ": the runs'\n";
  for (size_t a = 0; a < axes.size(); ++a) {
    for (const auto& m : shown) {
      gp << "set title '" << GnuplotQuoted(axes[a] + " " + m) << "'\nplot '" << csv << "' every ::1 using (1):" << col(a, m) << " linecolor rgb '#1f77b4'\n";
    }
  }
  gp << "unset multiplot\n";
  size_t factor_col = 3;
  std::vector<const config::Varied*> varied;
  for (const auto& v : spec.vary) varied.push_back(&v);
  for (const auto& v : spec.grid) varied.push_back(&v);
  for (const auto* v : varied) {
    std::string file = "vary_" + v->name + ".png";
    std::replace(file.begin(), file.end(), '/', '_');
    gp << "set terminal pngcairo size 800," << 60 + 260 * axes.size() << " font 'sans,9' noenhanced\nset output '" << GnuplotQuoted(dir + "/" + file) << "'\n"
       << "set style data points\nset xtics auto\nset key top right\nset xlabel '" << GnuplotQuoted(v->name) << " (factor)'\n"
       << "set multiplot layout " << axes.size() << ",1\n";
    for (size_t a = 0; a < axes.size(); ++a) {
      gp << "set title ''\nset ylabel '" << GnuplotQuoted(axes[a] + " iae") << "'\nplot '" << csv << "' every ::1 using " << factor_col << ":($" << failed_col
         << " == 0 ? $" << col(a, "iae") << " : 1/0) pointtype 7 pointsize 0.5 linecolor rgb '#1f77b4' title 'passed', '' every ::1 using " << factor_col << ":($"
         << failed_col << " == 1 ? $" << col(a, "iae") << " : 1/0) pointtype 7 pointsize 0.6 linecolor rgb '#d62728' title 'failed'\n";
    }
    gp << "unset multiplot\nunset xlabel\n";
    ++factor_col;
  }
  const std::string script = dir + "/plot.gp";
  std::ofstream(script) << gp.str();
  return RunGnuplot(script, dir);
}

// The runs `indices`, `workers` at a time, each `rotorlab experiment` on its prepared scenario;
// each run's exit code goes to its directory's exit_code (what the gathering reads, here or after a
// Slurm job). `done` is called after each.
void RunLocally(const std::string& self, const std::string& dir, const std::vector<uint64_t>& indices, unsigned workers, const char* engine,
                const std::function<void(uint64_t index, int exit_code)>& done) {
  struct Running {
    uint64_t index;
    std::unique_ptr<ChildProcess> process;
  };
  std::vector<Running> running;
  size_t next = 0;
  while (next < indices.size() || !running.empty()) {
    while (next < indices.size() && running.size() < workers) {
      const std::string run_dir = RunDir(dir, indices[next]);
      running.push_back({indices[next], std::make_unique<ChildProcess>(std::vector<std::string>{self, "experiment", run_dir + "/scenario.toml", "--out", run_dir,
                                                                                                "--engine", engine, "--no-plots", "--no-mcap", "-q"},
                                                                       run_dir + "/run.log", run_dir + "/run.log")});
      ++next;
    }
    bool reaped = false;
    for (auto it = running.begin(); it != running.end();) {
      if (it->process->running()) {
        ++it;
        continue;
      }
      const int rc = it->process->WaitFor(0).value_or(-1);
      std::ofstream(RunDir(dir, it->index) + "/exit_code") << rc << "\n";
      done(it->index, rc);
      it = running.erase(it);
      reaped = true;
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// A run's recorded exit code; -1 if it has none (it never ran, or its task died).
int ExitCodeOf(const std::string& dir, uint64_t index) {
  std::ifstream in(RunDir(dir, index) + "/exit_code");
  int rc = -1;
  return in >> rc ? rc : -1;
}

// The Slurm job array: `tasks` tasks, task K running the runs K, K + tasks, ... with this binary
// (`rotorlab campaign SPEC --out DIR --task K --tasks N`). Waits for the whole array (sbatch --wait),
// showing the progress from the runs' exit_code files. False (said) if sbatch failed.
bool RunOnSlurm(const std::string& self, const std::string& spec_path, const std::string& dir, uint64_t total, unsigned tasks, const char* engine,
                CampaignProgress& progress) {
  const std::string slurm_dir = dir + "/slurm";
  fs::create_directories(slurm_dir);
  const std::string script = slurm_dir + "/campaign.sbatch";
  {
    std::ofstream out(script);
    out << "#!/bin/sh\n# rotorlab campaign " << spec_path << " --out " << dir << " --slurm (written by rotorlab campaign)\n"
        << "#SBATCH --job-name=rotorlab-campaign\n#SBATCH --array=0-" << tasks - 1 << "\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
        << "#SBATCH --output=" << slurm_dir << "/task-%a.out\n"
        << "exec '" << self << "' campaign '" << fs::absolute(spec_path).string() << "' --out '" << dir << "' --engine " << engine
        << " --task \"$SLURM_ARRAY_TASK_ID\" --tasks " << tasks << " -q\n";
  }
  ChildProcess sbatch({"sbatch", "--wait", "--parsable", script}, slurm_dir + "/sbatch.out", slurm_dir + "/sbatch.err");
  uint64_t shown = 0;
  while (sbatch.running()) {
    uint64_t done = 0, failed_runs = 0;
    for (uint64_t i = 0; i < total; ++i) {
      const int rc = ExitCodeOf(dir, i);
      if (rc >= 0) ++done;
      if (rc > 0) ++failed_runs;
    }
    if (done != shown) progress.Update(done, failed_runs);
    shown = done;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  const int rc = sbatch.WaitFor(0).value_or(-1);
  if (rc != 0) {
    std::fprintf(stderr, "rotorlab campaign: sbatch exited %d (the job %s): %s\n", rc, sbatch.Stdout().c_str(), sbatch.Stderr().c_str());
    return false;
  }
  return true;
}

}  // namespace

int RunCampaign(const CampaignOptions& options) {
  const config::CampaignSpec spec = config::LoadCampaign(options.spec);
  const std::string dir = fs::absolute(options.out_dir).string();
  const uint64_t total = config::CampaignRunCount(spec);
  const unsigned workers = options.workers > 0 ? static_cast<unsigned>(options.workers) : std::max(1U, std::thread::hardware_concurrency());
  const std::string self = SelfPath();
  const char* engine = options.engine == Engine::kInproc ? "inproc" : "stack";

  if (options.task >= 0) {
    // One task of a Slurm job array: its share of the prepared runs, nothing gathered.
    std::vector<uint64_t> mine;
    for (uint64_t i = static_cast<uint64_t>(options.task); i < total; i += static_cast<uint64_t>(options.tasks)) mine.push_back(i);
    int worst = 0;
    RunLocally(self, dir, mine, workers, engine, [&](uint64_t, int rc) { worst = std::max(worst, rc == 0 ? 0 : 1); });
    return worst;
  }

  std::error_code ec;
  fs::create_directories(dir + "/runs", ec);
  if (ec) throw std::runtime_error("cannot create " + dir + "/runs: " + ec.message());
  // Every run's scenario first (a run is a function of (seed, index): the same file wherever it runs).
  std::vector<config::RunDraw> draws;
  draws.reserve(total);
  for (uint64_t i = 0; i < total; ++i) {
    draws.push_back(config::DrawRun(spec, i));
    const std::string run_dir = RunDir(dir, i);
    fs::create_directories(run_dir);
    fs::remove(run_dir + "/exit_code", ec);
    std::ofstream(run_dir + "/scenario.toml") << config::RunScenarioText(spec, draws.back());
  }
  // The first run's scenario checked before anything runs: a factor on a parameter the plant does
  // not have, or a controller parameter it refuses, is said once, not in every run.
  {
    ChildProcess check({self, "experiment", RunDir(dir, 0) + "/scenario.toml", "--out", RunDir(dir, 0), "--check"}, RunDir(dir, 0) + "/check.log",
                       RunDir(dir, 0) + "/check.log");
    const int rc = check.WaitFor(300.0).value_or(-1);
    if (rc != 0) {
      std::fprintf(stderr, "rotorlab campaign: the first run's scenario (%s/scenario.toml) was refused:\n%s", RunDir(dir, 0).c_str(), check.Stdout().c_str());
      return 2;
    }
  }
  const double period_s = 1.0 / config::LoadDeployment(RunDir(dir, 0) + "/deployment.toml").executive.rate_hz;
  const unsigned tasks = static_cast<unsigned>(std::min<uint64_t>(total, options.workers > 0 ? static_cast<uint64_t>(options.workers) : 16));
  if (!options.quiet) {
    std::fprintf(stderr, "campaign %s: %llu runs of %s (%zu varied, %zu swept), %u %s%s, engine %s -> %s\n", spec.path.c_str(),
                 static_cast<unsigned long long>(total), spec.scenario_path.c_str(), spec.vary.size(), spec.grid.size(), options.slurm ? tasks : workers,
                 options.slurm ? "Slurm array task" : "worker", (options.slurm ? tasks : workers) == 1 ? "" : "s", engine, dir.c_str());
  }

  CampaignProgress progress(total, options.quiet);
  progress.Update(0, 0);
  const auto t_start = std::chrono::steady_clock::now();
  if (options.slurm) {
    if (!RunOnSlurm(self, options.spec, dir, total, tasks, engine, progress)) return 1;
  } else {
    std::vector<uint64_t> all(total);
    for (uint64_t i = 0; i < total; ++i) all[i] = i;
    uint64_t done = 0, did_not_run = 0;
    RunLocally(self, dir, all, workers, engine, [&](uint64_t, int rc) {
      ++done;
      if (rc != 0) ++did_not_run;
      progress.Update(done, did_not_run);
    });
  }
  progress.Done();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  // Gathered the same way wherever the runs ran: from their directories.
  std::vector<RunResult> results;
  results.reserve(total);
  uint64_t failed = 0;
  for (uint64_t i = 0; i < total; ++i) {
    results.push_back(Collect(i, draws[i], RunDir(dir, i), ExitCodeOf(dir, i), period_s));
    if (!results.back().failure.empty()) ++failed;
  }

  std::vector<std::string> axes;
  for (const auto& r : results) {
    for (const auto& [a, _] : r.axes) {
      if (std::find(axes.begin(), axes.end(), a) == axes.end()) axes.push_back(a);
    }
  }
  uint64_t not_run = 0;
  for (const auto& r : results) not_run += r.has_metrics ? 0 : 1;
  WriteRunsCsv(dir + "/runs.csv", spec, results, axes);
  std::ofstream(dir + "/summary.json") << Summary(results, axes, failed, not_run);
  const bool plotted = options.plots && !axes.empty() && WriteCampaignPlots(dir, spec, axes);
  if (!options.quiet) {
    std::fprintf(stderr, "%llu runs in %.1f s (%.2f runs/s), %llu failed, %llu did not run; wrote %s/runs.csv, summary.json%s\n",
                 static_cast<unsigned long long>(results.size()), wall_s, static_cast<double>(results.size()) / wall_s, static_cast<unsigned long long>(failed),
                 static_cast<unsigned long long>(not_run), dir.c_str(), plotted ? ", boxplots.png, vary_*.png" : "");
  }
  if (not_run > 0) {
    for (const auto& r : results) {
      if (!r.has_metrics) {
        std::fprintf(stderr, "rotorlab campaign: run %llu %s (logs in %s)\n", static_cast<unsigned long long>(r.index), r.failure.c_str(), RunDir(dir, r.index).c_str());
        break;
      }
    }
    return 1;
  }
  return 0;
}

}  // namespace rotorlab::tools
